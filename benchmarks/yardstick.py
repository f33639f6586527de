"""The yardstick: the same model as govjax's scan, as a plain compiled sequential loop (numba).

Written for the benchmark only (numba is a benchmark dependency, benchmarks/requirements.txt),
from MODEL.md and the discretisation that govjax documents, not by calling govjax: one loop
over integration steps with every state in a local scalar, the delay in a ring buffer, the
indicators accumulated on the fly, nothing of the record's length stored. No fastmath (it
would reorder float64 sums and break the 1e-9 agreement the benchmark checks).

``run(df, settings, open_loop, closed_loop, ...)`` returns the same indicators as
``govjax.simulate``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

F0 = 50.0


@njit(inline="always")
def _gov_step(e, st, buf, kp, ki, bp, a_f, edz, efdz, a_y, ramp, dt, by, n_d, frac):
    """One governor step; st = [lin, fdz, integ, x, z, ptr]; buf ring of z (oldest at ptr)."""
    lin, fdz, integ, x, z = st[0], st[1], st[2], st[3], st[4]
    p = int(st[5])
    L = n_d + 1
    # dead zone, floating dead zone (play), linear filter
    e1 = max(e - edz, 0.0) - max(-e - edz, 0.0)
    h = 0.5 * efdz
    lo, hi = e1 - h, e1 + h
    fdz = min(max(fdz, lo), hi)
    ef = a_f * lin + (1.0 - a_f) * fdz
    # backlash on the servo output
    hb = 0.5 * by
    z = min(max(z, x - hb), x + hb)
    # delay: y = (1 - frac) z[k-n] + frac z[k-n-1]; ring holds z[k-n-1] (at p) .. z[k-1]
    if n_d >= 1:
        p1 = p + 1
        if p1 == L:
            p1 = 0
        z_n = buf[p1]
    else:
        z_n = z
    if frac != 0.0:
        y = (1.0 - frac) * z_n + frac * buf[p]
    else:
        y = z_n
    buf[p] = z
    p += 1
    if p == L:
        p = 0
    # PI with droop on the final GVO, servo lag; eps held over the step
    eps = ef - bp * y
    x = a_y * x + (1.0 - a_y) * (kp * eps + ki * integ) + ki * eps * ramp
    integ = integ + eps * dt
    st[0], st[1], st[2], st[3], st[4], st[5] = ef, fdz, integ, x, z, p
    return y


@njit(inline="always")
def _at_rest(e0, st, buf, ki, bp, edz, efdz, by):
    """The governor held at the constant error e0 (docs/model.md section 5), in place."""
    e1 = max(e0 - edz, 0.0) - max(-e0 - edz, 0.0)
    h = 0.5 * efdz
    f = max(e1 - h, 0.0) - max(-e1 - h, 0.0)
    y = f / bp
    x = y + (0.5 * by if y > 0 else (-0.5 * by if y < 0 else 0.0))
    st[0], st[1], st[2], st[3], st[4], st[5] = f, f, x / ki, x, y, 0.0
    buf[:] = y
    return y


@njit
def _kernel(df, n_sub, m_out, linear, threshold, stop_tol, kp, ki, bp, a_f, edz, efdz,
            a_y, ramp, dt, by, n_d, frac, a_q, b_q, k_pl, a_g, d_grid, a_p, do_open,
            do_closed):
    L = n_d + 1
    g_open = np.zeros(6)
    b_open = np.zeros(L)
    g_ref = np.zeros(6)
    b_ref = np.zeros(L)
    g_cl = np.zeros(6)
    b_cl = np.zeros(L)
    a_f_ref = 0.0
    # every governor at rest at the first sample, each plant at rest at its opening
    y_open0 = _at_rest(-df[0], g_open, b_open, ki, bp, edz, efdz, by)
    y_ref0 = _at_rest(-df[0], g_ref, b_ref, 5.0 / 12.0, 0.04, 0.0, 0.0, by)
    y_cl0 = _at_rest(-df[0], g_cl, b_cl, ki, bp, edz, efdz, by)
    # movement counter
    y_prev = y_open0
    direction = 0.0
    current = 0.0
    count = 0.0
    distance = 0.0
    raw = 0.0
    # moments
    fs1 = fs2 = ms1 = ms2 = 0.0
    # plant lag states r: the lag's response to the past GVO (the first-order hold below)
    r_ref = (1.0 - b_q) * y_ref0
    r = (1.0 - b_q) * y_cl0
    f_cl = df[0]
    w_f = d_grid * df[0]
    c_inv = d_grid / (1.0 - a_g)
    c_grid = (1.0 - a_g) / d_grid
    n_iv = df.shape[0] - 1
    for i in range(n_iv):
        f0 = df[i]
        f1 = df[i + 1]
        ms1 += F0 * f0
        ms2 += (F0 * f0) * (F0 * f0)
        if do_closed:
            fs1 += F0 * f_cl
            fs2 += (F0 * f_cl) * (F0 * f_cl)
        slope = f1 - f0
        fm = f0
        for j in range(n_sub):
            if linear:
                fn = f0 + slope * ((j + 1) / n_sub)
            else:
                fn = f1 if j + 1 >= n_sub else f0
            if do_open:
                y = _gov_step(-fm, g_open, b_open, kp, ki, bp, a_f, edz, efdz, a_y, ramp, dt,
                              by, n_d, frac)
                if j % m_out == 0:
                    dy = y - y_prev
                    ady = abs(dy)
                    if ady > stop_tol:
                        s = 1.0 if dy > 0 else -1.0
                    else:
                        s = 0.0
                    if s != 0.0 and s == direction:
                        current += ady
                    else:
                        if direction != 0.0 and current >= threshold:
                            count += 1.0
                            distance += current
                        current = ady if s != 0.0 else 0.0
                    direction = s
                    raw += ady
                    y_prev = y
            if do_closed:
                y_r = _gov_step(-fm, g_ref, b_ref, 1.0, 5.0 / 12.0, 0.04, a_f_ref, 0.0, 0.0,
                                a_y, ramp, dt, by, n_d, frac)
                q_ref = r_ref + b_q * y_r
                r_ref = a_q * q_ref + (1.0 - a_q - b_q) * y_r
                pm_ref = k_pl * (3.0 * q_ref - 2.0 * y_r)
                w_f = a_p * w_f + (1.0 - a_p) * (c_inv * (fn - a_g * fm))
                p_load = pm_ref - w_f
                y_c = _gov_step(-f_cl, g_cl, b_cl, kp, ki, bp, a_f, edz, efdz, a_y, ramp, dt,
                                by, n_d, frac)
                q = r + b_q * y_c
                r = a_q * q + (1.0 - a_q - b_q) * y_c
                pm = k_pl * (3.0 * q - 2.0 * y_c)
                f_cl = a_g * f_cl + c_grid * (pm - p_load)
            fm = fn
    if direction != 0.0 and current >= threshold:
        count += 1.0
        distance += current
    return distance, count, raw, fs1, fs2, ms1, ms2, float(n_iv)


def run(df, settings=None, *, open_loop=True, closed_loop=True, dt=0.01, interval_s=1.0,
        output_step=0.2, interp="linear", threshold=0.0, stop_tol=1e-12, ty=0.25, by=0.00029,
        td=0.097, k=0.4, tw=1.5, m=13.0, d=0.5, tp=0.1):
    """Indicators of one setting (a dict of kp, ki, bp, tf, dead_zone, floating_dead_zone)."""
    s = dict(kp=1.0, ki=5.0 / 12.0, bp=0.04, tf=0.0, dead_zone=0.0, floating_dead_zone=0.0)
    s.update(settings or {})
    n_sub = int(round(interval_s / dt))
    m_out = int(round(output_step / dt))
    a_y = math.exp(-dt / ty)
    ramp = dt - ty * (1.0 - a_y)
    a_f = math.exp(-dt / s["tf"]) if s["tf"] > 0 else 0.0
    # the turbine's lag 1/(1 + 0.5 Tw s) for a GVO linear between steps (first-order hold,
    # exact): q[k] = a q[k-1] + (1 - a) y[k-1] + b (y[k] - y[k-1])
    a_q = math.exp(-dt / (0.5 * tw))
    b_q = 1.0 - 0.5 * tw * (1.0 - a_q) / dt
    dd = td / dt
    n_d = int(math.floor(dd + 1e-9))
    frac = max(dd - n_d, 0.0)
    if frac < 1e-9:
        frac = 0.0
    out = _kernel(np.ascontiguousarray(df, np.float64), n_sub, m_out, interp == "linear",
                  float(threshold), float(stop_tol), float(s["kp"]), float(s["ki"]),
                  float(s["bp"]), a_f, float(s["dead_zone"]), float(s["floating_dead_zone"]),
                  a_y, ramp, float(dt), float(by), n_d, frac, a_q, b_q, float(k), math.exp(-dt * d / m), float(d), math.exp(-dt / tp),
                  bool(open_loop), bool(closed_loop))
    dist, count, raw, fs1, fs2, ms1, ms2, n = out

    def mstd(s1, s2):
        mean = s1 / n
        return mean, math.sqrt(max(s2 / n - mean * mean, 0.0))

    fm, fsd = mstd(fs1, fs2) if closed_loop else (math.nan, math.nan)
    mm, msd = mstd(ms1, ms2)
    return dict(distance_pu=dist if open_loop else math.nan,
                movements=count if open_loop else math.nan,
                raw_distance_pu=raw if open_loop else math.nan,
                freq_mean_offset_hz=-fm, freq_std_hz=fsd,
                measured_mean_offset_hz=-mm, measured_std_hz=msd)
