"""An independent plain-Python implementation of docs/model.md, for checking the JAX scans.

Written from docs/model.md's equations, not from govjax's step functions: one loop over
integration steps with Python floats, storing nothing but the running sums. Every governor
starts at rest at the record's first sample (docs/model.md section 5).
"""

from __future__ import annotations

import math


def simulate_reference(df, *, kp=1.0, ki=5 / 12, bp=0.04, tf=0.0, dead_zone=0.0,
                       floating_dead_zone=0.0, ty=0.25, by=0.00029, td=0.097, dt=0.01,
                       interval=1.0, output_step=0.2, interp="linear", threshold=0.0,
                       K=0.4, Tw=1.5, M=13.0, D=0.5, tp=0.1, closed_loop=True,
                       record=False, reference=None):
    """``reference``: the settings of the grid inverse's reference governor (a dict of kp, ki,
    bp, tf, dead_zone, floating_dead_zone; missing ones are Table 1's, filters off)."""
    rs = dict(kp=1.0, ki=5 / 12, bp=0.04, tf=0.0, dead_zone=0.0, floating_dead_zone=0.0)
    rs.update(reference or {})
    a_f_ref = math.exp(-dt / rs["tf"]) if rs["tf"] > 0 else 0.0
    n_sub = int(round(interval / dt))
    m = int(round(output_step / dt))
    a_y = math.exp(-dt / ty)
    a_f = math.exp(-dt / tf) if tf > 0 else 0.0
    tau_q = 0.5 * Tw
    a_q = math.exp(-dt / tau_q)

    def plant(q0, y0, y1):
        # tau q' = y - q with y a ramp from y0 to y1 over the step (first-order hold): the
        # particular solution y0 + s (t - tau) plus the decaying (q0 - y0 + s tau) e^(-t/tau)
        s = (y1 - y0) / dt
        return y1 - s * tau_q * (1 - a_q) + (q0 - y0) * a_q

    a_g = math.exp(-dt * D / M)
    a_p = math.exp(-dt / tp)
    d_steps = td / dt
    n_d = int(math.floor(d_steps + 1e-9))
    frac = d_steps - n_d
    if frac < 1e-9:
        frac = 0.0

    def new_gov(e0, ki, bp, edz, efdz):
        # at rest at the constant error e0 (docs/model.md section 5): the dead zone's output,
        # the play operator reached from 0 (trailing its input by half its band), the PI at
        # eps = 0 (y = e_f / bp, x = Ki I), the servo leading the backlash by half its width;
        # e_f (linear filter), play output, integral, lag, backlash output, z history (newest last)
        e1 = e0 - edz if e0 > edz else (e0 + edz if e0 < -edz else 0.0)
        f = e1 - efdz / 2 if e1 > efdz / 2 else (e1 + efdz / 2 if e1 < -efdz / 2 else 0.0)
        y = f / bp
        x = y + (0.5 * by if y > 0 else (-0.5 * by if y < 0 else 0.0))
        return {"lin": f, "fdz": f, "I": x / ki, "x": x, "z": y, "hist": [y] * (n_d + 1)}

    def gov_step(g, e, kp, ki, bp, tf_a, edz, efdz):
        # dead zone
        if e > edz:
            e1 = e - edz
        elif e < -edz:
            e1 = e + edz
        else:
            e1 = 0.0
        # floating dead zone: play operator of total width efdz
        lo, hi = e1 - efdz / 2, e1 + efdz / 2
        g["fdz"] = min(max(g["fdz"], lo), hi)
        # linear filter 1/(Tf s + 1), input held over the step ending now
        g["lin"] = tf_a * g["lin"] + (1 - tf_a) * g["fdz"]
        ef = g["lin"]
        # backlash on the lag output
        g["z"] = min(max(g["z"], g["x"] - by / 2), g["x"] + by / 2)
        # delay: Td = (n_d + frac) dt between z[k - n_d] and z[k - n_d - 1]
        hist = g["hist"]  # z[k-n_d-1] .. z[k-1]
        z_n = hist[1] if n_d >= 1 else g["z"]
        y = (1 - frac) * z_n + frac * hist[0]
        hist.pop(0)
        hist.append(g["z"])
        # PI with droop on the final GVO, then the servo lag, eps held over the step:
        # x(t) obeys Ty x' = Kp eps + Ki (I + eps t) - x
        eps = ef - bp * y
        u0 = kp * eps + ki * g["I"]
        g["x"] = u0 + (g["x"] - u0) * a_y + ki * eps * (dt - ty * (1 - a_y))
        g["I"] += eps * dt
        return y

    e0 = -df[0]
    gov = new_gov(e0, ki, bp, dead_zone, floating_dead_zone)
    ref = new_gov(e0, rs["ki"], rs["bp"], rs["dead_zone"], rs["floating_dead_zone"])
    cl = new_gov(e0, ki, bp, dead_zone, floating_dead_zone)
    q_ref, q_cl = ref["z"], cl["z"]   # the plants' lag states, at rest at their GVO
    yr_prev, yc_prev = ref["z"], cl["z"]  # the plants' GVO at the previous step
    f_cl = df[0]
    w_f = D * df[0]
    # movement counter, from the GVO at rest
    y_prev, direction, cur, count, dist = gov["z"], 0, 0.0, 0, 0.0
    s1 = s2 = 0.0
    n_stat = 0
    samples = []  # the open-loop GVO at every output sample (``record``)
    for i in range(len(df) - 1):
        f0, f1 = df[i], df[i + 1]
        s1 += 50 * f_cl
        s2 += (50 * f_cl) ** 2
        n_stat += 1
        for j in range(n_sub):
            if interp == "linear":
                fm = f0 + (f1 - f0) * j / n_sub
                fn = f0 + (f1 - f0) * (j + 1) / n_sub
            else:
                fm = f0
                fn = f1 if j + 1 == n_sub else f0
            y = gov_step(gov, -fm, kp, ki, bp, a_f, dead_zone, floating_dead_zone)
            if j % m == 0:
                if record:
                    samples.append(y)
                dy = y - y_prev
                s = (1 if dy > 0 else -1) if abs(dy) > 1e-12 else 0
                if s != 0 and s == direction:
                    cur += abs(dy)
                else:
                    if direction != 0 and cur >= threshold:
                        count += 1
                        dist += cur
                    direction, cur = s, (abs(dy) if s else 0.0)
                y_prev = y
            if closed_loop:
                yr = gov_step(ref, -fm, rs["kp"], rs["ki"], rs["bp"], a_f_ref, rs["dead_zone"],
                              rs["floating_dead_zone"])
                q_ref, yr_prev = plant(q_ref, yr_prev, yr), yr
                pm_ref = K * (3 * q_ref - 2 * yr)
                w = D / (1 - a_g) * (fn - a_g * fm)      # exact inverse of the discrete grid
                w_f = a_p * w_f + (1 - a_p) * w           # then the pole 1/(tp s + 1)
                p_load = pm_ref - w_f
                yc = gov_step(cl, -f_cl, kp, ki, bp, a_f, dead_zone, floating_dead_zone)
                q_cl, yc_prev = plant(q_cl, yc_prev, yc), yc
                pm = K * (3 * q_cl - 2 * yc)
                f_cl = a_g * f_cl + (1 - a_g) / D * (pm - p_load)
    if direction != 0 and cur >= threshold:
        count += 1
        dist += cur
    mean = s1 / n_stat
    std = math.sqrt(max(s2 / n_stat - mean * mean, 0.0))
    out = dict(distance_pu=dist, movements=count, freq_mean_offset_hz=-mean, freq_std_hz=std)
    if record:
        out["y_open"] = samples
    return out
