"""Plots of an FCR check (``govjax fcr --plot OUT.png``): matplotlib, Agg backend.

FCR-N, four panels: the Nyquist curve of F F_FME G_stab with Req. 8's circle and the forbidden
part of the negative real axis; Req. 9's performance curve against 1/|D|; the step sequence
(Req. 1); the Bode plot of F. FCR-D, six: Nyquist, Req. 9, Bode; the ramp sequence (Req. 1, 1b),
ramp 5 (Req. 2, 3) and ramps 1-2 with Req. 4's window. "simulated" is the non-linear sine
tests (F interpolated between the tested periods), "linear" the analytic F without backlash.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import fcr
from .text import settings_text

C_SIM = "tab:blue"
C_LIN = "tab:orange"
C_LIM = "tab:red"


def _settings_text(rep) -> str:
    """The settings (the one formatter, ``text.settings_text``) and the plant's B_y and T_w."""
    return (settings_text(rep.params)
            + f"; By {rep.mech.by:g} pu, Tw {getattr(rep.turbine, 'tw', float('nan')):g} s")


def _verdict(rep, rid, basis):
    rs = [r for r in rep.requirements if r.id == rid and r.basis == basis]
    if not rs:
        return ""
    r = min(rs, key=lambda r: r.margin)
    return f"{'pass' if r.passed else 'FAIL'}, margin {r.margin:+.3f}"


def _fme(rep, w):
    """F_FME(jw) of the report's T_FME (applied once, to the frequency-domain checks)."""
    return np.asarray(fcr.measurement_response(w, rep.extra.get("t_fme_s", 0.0)))


def _fme_text(rep) -> str:
    t = rep.extra.get("t_fme_s", 0.0)
    return f"with F_FME, T_FME {t:g} s" if t else "no F_FME"


def nyquist(ax, rep):
    pr = fcr.product(rep.product)
    w = rep.linear["w"]
    g = np.asarray(pr.stability_grid.response(w)) * _fme(rep, w)
    lin = rep.linear["f"] * g
    th = np.linspace(0, 2 * math.pi, 400)
    r = fcr.STABILITY_RADIUS
    ax.fill(-1 + r * np.cos(th), r * np.sin(th), color=C_LIM, alpha=0.12, lw=0)
    ax.plot(-1 + r * np.cos(th), r * np.sin(th), color=C_LIM, lw=1.5, label="Req. 8 circle r = 0.43")
    rr = r * fcr.MARGIN_FACTOR
    ax.plot(-1 + rr * np.cos(th), rr * np.sin(th), color=C_LIM, lw=1, ls="--",
            label="0.95 x 0.43 (accepted)")
    ax.plot([-1], [0], "+", color=C_LIM, ms=10)
    ax.plot(lin.real, lin.imag, color=C_LIN, lw=2,
            label=f"linear, no backlash ({_verdict(rep, 'Req. 8', 'linear')})")
    if float(rep.params.dead_zone) or float(rep.params.floating_dead_zone):
        ign = rep.linear["f_ignore_dead_zones"] * g
        ax.plot(ign.real, ign.imag, color=C_LIN, lw=1, ls=":", label="linear, dead zones ignored")
    if rep.sine is not None:
        si = rep.sine["f_interp"] * g
        ax.plot(si.real, si.imag, color=C_SIM, lw=1.2,
                label=f"simulated sine tests ({_verdict(rep, 'Req. 8', 'simulated')})")
        wp = 2 * math.pi / rep.sine["periods"]
        pts = rep.sine["f"] * np.asarray(pr.stability_grid.response(wp)) * _fme(rep, wp)
        ax.plot(pts.real, pts.imag, "o", color=C_SIM, ms=4)
        placed = []
        for T, z in sorted(zip(rep.sine["periods"], pts), key=lambda q: -q[0]):
            if -3.2 < z.real < 1.2 and -3.2 < z.imag < 1.2 and \
                    all(abs(z - q) > 0.2 for q in placed):
                placed.append(z)
                ax.annotate(f"{T:g} s", (z.real, z.imag), textcoords="offset points",
                            xytext=(5, 3), fontsize=7, color=C_SIM)
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.plot([-3.2, fcr.CROSSING_LIMIT], [0, 0], color=C_LIM, lw=3, alpha=0.5,
            label="no crossing left of -0.5915")
    ax.set_xlim(-3.2, 1.2)
    ax.set_ylim(-3.2, 1.2)
    ax.set_aspect("equal")
    ax.set_xlabel("Re F G_stab")
    ax.set_ylabel("Im F G_stab")
    per = rep.extra.get("periods_s", fcr.PERIODS)
    loop = rep.extra.get("closed_loop", {})
    ax.set_title(f"Req. 8: F G_stab, {min(per):g}-{max(per):g} s, {_fme_text(rep)}; "
                 f"encirclements {loop.get('encirclements', '?')}", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")


def _period_axis(ax):
    ax.set_xscale("log")
    ax.set_xlim(fcr.PERIODS[-1], fcr.PERIODS[0])
    ax.set_xlabel("period T [s] (frequency rises to the right)")
    ax.set_xticks([10, 15, 25, 40, 60, 90, 150, 300])
    ax.set_xticklabels(["10", "15", "25", "40", "60", "90", "150", "300"])
    ax.grid(True, which="both", alpha=0.3)


def performance(ax, rep):
    pr = fcr.product(rep.product)
    w = rep.linear["w"]
    T = 2 * math.pi / w
    g = np.asarray(pr.performance_grid.response(w))
    inv_d = np.abs(1.0 / np.asarray(fcr.disturbance_response(w)))
    fme = _fme(rep, w)
    lin = fcr.MARGIN_FACTOR * np.abs(g / (1 + rep.linear["f"] * fme * g))
    ax.plot(T, inv_d, color=C_LIM, lw=1.5, label="limit |1/D|, D = 1/(70 s + 1)")
    ax.plot(T, lin, color=C_LIN, lw=2,
            label=f"linear: 0.95 |G/(1+FG)| ({_verdict(rep, 'Req. 9', 'linear')})")
    if rep.sine is not None:
        si = fcr.MARGIN_FACTOR * np.abs(g / (1 + rep.sine["f_interp"] * fme * g))
        ax.plot(T, si, color=C_SIM, lw=1.2,
                label=f"simulated ({_verdict(rep, 'Req. 9', 'simulated')})")
        wp = 2 * math.pi / rep.sine["periods"]
        gp = np.asarray(pr.performance_grid.response(wp))
        fp = rep.sine["f"] * _fme(rep, wp)
        ax.plot(rep.sine["periods"], fcr.MARGIN_FACTOR * np.abs(gp / (1 + fp * gp)),
                "o", color=C_SIM, ms=4)
    ax.fill_between(T, inv_d, max(inv_d.max(), lin.max()) * 1.5, color=C_LIM, alpha=0.08)
    ax.set_yscale("log")
    _period_axis(ax)
    ax.set_ylabel("normalised frequency per normalised disturbance")
    ax.set_title(f"Req. 9: 0.95 |G_perf/(1 + F G_perf)| < |1/D|, {_fme_text(rep)}", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")


def bode(ax, rep):
    w = rep.linear["w"]
    T = 2 * math.pi / w
    ax.plot(T, np.abs(rep.linear["f"]), color=C_LIN, lw=2, label="|F| linear, no backlash")
    ax2 = ax.twinx()
    ph = np.degrees(np.unwrap(np.angle(rep.linear["f"][::-1])))[::-1]
    ax2.plot(T, ph, color=C_LIN, lw=1, ls="--")
    if rep.sine is not None:
        ax.plot(rep.sine["periods"], rep.sine["gain"], "o", color=C_SIM, ms=4,
                label="|F| simulated sine tests")
        ax2.plot(rep.sine["periods"], rep.sine["phase_deg"], "s", color=C_SIM, ms=3, mfc="none")
    ax.plot([], [], color="0.3", ls="--", label="phase (right axis; squares simulated)")
    _period_axis(ax)
    ax.set_yscale("log")
    ax.set_ylabel("|F| (1 = full theoretical activation)")
    ax2.set_ylabel("phase of F [deg]")
    ax.set_title("normalised unit response F(jw)", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")


def step_test(ax, rep):
    st = rep.steps["series"]
    t = st["t"] / 60.0
    ax.plot(t, st["dp"] / st["capacity"], color=C_SIM, lw=1.2, label="dP / dP_ss,theoretical")
    ends = st["ends"]
    dt = rep.dt
    m = int(round(fcr.STEADY_WINDOW_S / dt))
    base = 0.5 * (float(np.mean(st["dp"][ends[2] - m:ends[2]]))
                  + float(np.mean(st["dp"][ends[5] - m:ends[5]]))) / st["capacity"]
    for idx, sign in ((3, 1.0), (4, -1.0)):
        a, b = (ends[idx] - m) * dt / 60, ends[idx] * dt / 60
        lo, hi = base + sign * fcr.REQ1_BAND[0], base + sign * fcr.REQ1_BAND[1]
        ax.fill_between([a, b], min(lo, hi), max(lo, hi), color=C_LIM, alpha=0.25, lw=0)
    ax.plot([], [], color=C_LIM, alpha=0.4, lw=6,
            label="Req. 1 band: -5 % / +20 % from 1/2 (P_ss,0 + P_ss,3)")
    ax2 = ax.twinx()
    ax2.plot(t, st["f_hz"], color="0.5", lw=0.8)
    ax2.set_ylabel("frequency [Hz]", color="0.4")
    ax2.set_ylim(49.6, 50.4)
    ax.set_ylim(-1.6, 1.6)
    ax.set_xlabel("time [min]")
    ax.set_ylabel("activation (1 = theoretical)")
    r1 = [r for r in rep.requirements if r.id == "Req. 1"]
    ax.set_title("Req. 1 FCR-N step sequence: "
                 + ", ".join(f"{r.value:.3f} ({'pass' if r.passed else 'FAIL'})" for r in r1),
                 fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")


def ramp_sequence(ax, rep):
    """The whole FCR-D ramp sequence with the Req. 1 / 1b levels."""
    rs = rep.ramps["series"]
    ax.plot(rs["t"], rs["dp_act"] / rs["capacity"], color=C_SIM, lw=1.2,
            label="activation dP / dP_th")
    ax2 = ax.twinx()
    ax2.plot(rs["t"], rs["f_hz"], color="0.5", lw=0.8)
    ax2.set_ylabel("frequency [Hz]", color="0.4")
    for k, (_, _, _, hold) in enumerate(rs["times"]):
        ax.axvline(hold, color="0.85", lw=0.6)
    rq = [r for r in rep.requirements if r.id in ("Req. 1", "Req. 1b")]
    ax.set_title("FCR-D ramps (Tab. 4): " + ", ".join(
        f"{r.id} {r.value:.3f} ({'pass' if r.passed else 'FAIL'})" for r in rq), fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("activation (1 = theoretical)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")


def ramp_test(ax, rep, which="activation"):
    """Ramp 5 (Req. 2, 3) or ramps 1-2 with Req. 4's running integral."""
    rs = rep.ramps["series"]
    t, cap, times = rs["t"], rs["capacity"], rs["times"]
    if which == "activation":
        t0 = times[4][0]
        ref = rep.ramps["activation"]["reference_pu"]
        m = (t >= t0 - 5) & (t <= t0 + 40)
        ax.plot(t[m] - t0, (rs["dp_act"][m] - ref) / cap, color=C_SIM, lw=1.5,
                label="ramp 5 to 49.0/51.0 Hz")
        ax.plot([fcr.REQ2_TIME_S], [fcr.REQ2_FRACTION], "v", color=C_LIM, ms=8,
                label="Req. 2: >= 0.86 at 7.5 s")
        ax.axvspan(0, fcr.REQ2_TIME_S, color="0.9")
        a = rep.ramps["activation"]
        title = f"FCR-D activation: Req. 2 {a['req2']:.3f}, Req. 3 {a['req3_s']:.2f} s (>= 3.2 s)"
        ax.set_xlabel("time from the start of ramp 5 [s]")
    else:
        de = rep.ramps["deactivation"]
        t1 = times[0][0]
        m = (t >= t1 - 2) & (t <= de["t_n"] + fcr.REQ4_WINDOW_S + 5)
        d = rs["dp_act"] - float(np.interp(t1, t, rs["dp_act"]))
        ax.plot(t[m], d[m] / cap, color=C_SIM, lw=1.5, label="dP / dP_th (ramps 1-2)")
        ax.axhline(de["reference_pu"] / cap, color=C_LIM, lw=1, ls="--", label="ref")
        ax.axvspan(de["t_n"], de["t_n"] + fcr.REQ4_WINDOW_S, color="0.93")
        ax.axvline(de["t_n"], color=C_LIM, lw=0.8)
        title = (f"FCR-D deactivation: Req. 4 max running integral {de['req4_s']:.2f} s "
                 f"(<= 2.5 s, {de['integrand']}) at {de['t_max']:.1f} s")
        ax.set_xlabel("time [s]")
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
    ax.set_ylabel("activation (1 = theoretical)")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")


def plot_report(rep, path: str) -> str:
    from ..report.figures import pyplot

    plt = pyplot()

    if rep.product == "fcr-n":
        fig, axs = plt.subplots(2, 2, figsize=(13, 11))
        nyquist(axs[0, 0], rep)
        performance(axs[0, 1], rep)
        if rep.steps is not None and "series" in rep.steps:
            step_test(axs[1, 0], rep)
        else:
            axs[1, 0].axis("off")
        bode(axs[1, 1], rep)
    else:
        fig, axs = plt.subplots(2, 3, figsize=(19, 11))
        nyquist(axs[0, 0], rep)
        performance(axs[0, 1], rep)
        bode(axs[0, 2], rep)
        if rep.ramps is not None and "series" in rep.ramps:
            ramp_sequence(axs[1, 0], rep)
            ramp_test(axs[1, 1], rep, "activation")
            ramp_test(axs[1, 2], rep, "deactivation")
        else:
            for ax in axs[1]:
                ax.axis("off")
    verdict = "PASSES" if rep.passed else "FAILS"
    fig.suptitle(f"govjax fcr: {rep.product.upper()} {verdict} (simulated tests); "
                 f"{_settings_text(rep)}", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
