"""Text output of ``govjax fcr``: one setting's requirements and sine tests, and the table of
margins over the paper's settings (``analysis.fcr.assess`` / ``paper_summary``)."""

from __future__ import annotations

from ..analysis.fcr import FcrReport, product


def format_report(rep: FcrReport) -> str:
    """The report of ``assess`` as text: settings, capacity, requirements, sine tests, verdict."""
    pr = product(rep.product)
    p = rep.params
    lines = [
        f"govjax fcr: {pr.name.upper()} prequalification check (Nordic FCR technical requirements "
        "v1.1, 2025-03-28)",
        f"settings: Kp {float(p.kp):g}, Ki {float(p.ki):.4g} 1/s, bp {float(p.bp):g}, "
        f"Tf {float(p.tf):g} s, dead zone {float(p.dead_zone):g} pu, floating dead zone "
        f"{float(p.floating_dead_zone):g} pu; Ty {rep.mech.ty:g} s, By {rep.mech.by:g} pu, "
        f"Td {rep.mech.td:g} s; turbine {rep.turbine.as_dict()}; dt {rep.dt:g} s",
        f"capacity dP_ss,theoretical = ({pr.df_fcr_hz:g} Hz / 50) / bp = "
        f"{float(pr.capacity_pu(p.bp)):.4g} pu of rated power",
        _fme_line(rep),
        "",
        f"{'requirement':<8} {'what':<48} {'basis':<10} {'value':>9} {'limit':>12} "
        f"{'result':>6} {'margin':>9}",
    ]
    for r in rep.requirements:
        if r.relation == "in":
            lim = f"{r.limit[0]:g}..{r.limit[1]:g}"
        else:
            lim = f"{r.relation} {r.limit:.4g}"
        lines.append(f"{r.id:<8} {r.name[:48]:<48} {r.basis:<10} {r.value:>9.4f} {lim:>12} "
                     f"{'PASS' if r.passed else 'FAIL':>6} {r.margin:>+9.4f}  {r.source}")
    if rep.sine is not None:
        lines += ["", "sine tests: normalised unit response F (simulated | linear, no backlash)",
                  f"{'T [s]':>7} {'|F| sim':>9} {'phase sim':>10} {'|F| lin':>9} {'phase lin':>10}"]
        for T, g, ph, gl, pl in zip(rep.sine["periods"], rep.sine["gain"], rep.sine["phase_deg"],
                                    rep.linear["gain_at_periods"],
                                    rep.linear["phase_deg_at_periods"]):
            lines.append(f"{T:>7.0f} {g:>9.4f} {ph:>9.1f}d {gl:>9.4f} {pl:>9.1f}d")
    cap = rep.extra.get("capacity")
    if cap:
        k_ss = "n/a" if cap["k_ss"] is None else f"{cap['k_ss']:.3f}"
        lines += ["", f"reduction factors: K_ss {k_ss}, K_dyn {cap['k_dyn']:.3f}, K {cap['k']:.3f} "
                  f"({'>=' if cap['k_passed'] else '<'} {cap['k_min']:g}); capacity "
                  f"{cap['capacity_pu']:.4g} pu" + (f" = {cap['capacity_mw']:.3g} MW"
                                                   if "capacity_mw" in cap else "")]
    verdict = "PASSES" if rep.passed else "FAILS"
    lines += ["", f"simulated tests: {pr.name.upper()} {verdict}"]
    return "\n".join(lines)


def _fme_line(rep) -> str:
    t = rep.extra.get("t_fme_s", 0.0)
    per = rep.extra.get("periods_s", [])
    fme = (f"F_FME = 1/(1 + s {t:g} s) applied to Req. 8 and 9" if t
           else "no F_FME (T_FME 0: externally injected signal)")
    span = f"; sine periods {min(per):g} ... {max(per):g} s" if per else ""
    return fme + span


_SHORT = {"stability: min |1 + F G_stab|": "|1+FG|",
          "stability: negative real axis crossings of F G_stab": "axis",
          "stability: unstable closed-loop poles": "poles"}


def format_summary(rows, prod="fcr-n") -> str:
    """The margins of ``paper_summary`` as a text table (one row per setting)."""
    pr = product(prod)
    reqs = rows[0]["requirements"]

    def head(q):
        b = "sim" if q["basis"] == "simulated" else "lin"
        extra = ""
        if q["id"] == "Req. 1" and " at " in q["name"]:
            extra = " " + q["name"].split(" at ")[-1].split()[0]
        elif q["id"] == "Req. 1b":
            extra = " " + q["name"][-1]
        elif q["id"] == "Req. 8":
            extra = " " + _SHORT.get(q["name"], "")
        return f"{q['id']}{extra} {b}"

    freq = [k for k, q in enumerate(reqs) if q["id"] in ("Req. 8", "Req. 9")]
    t_fme = rows[0].get("t_fme_s", 0.0)
    lines = [f"{pr.name.upper()}: margins (pass: >= 0; Req. 8 axis, Req. 9, Req. 10 strictly > 0); "
             f"'both' = Req. 8 and Req. 9 pass; T_FME {t_fme:g} s; 'all' = every simulated test",
             f"{'setting':<31}" + "".join(f" {head(q):>15}" for q in reqs)
             + f" {'both sim':>9} {'both lin':>9} {'all':>4}"]
    for row in rows:
        qs = row["requirements"]
        cells = "".join(f" {format(q['margin'], '+.3f') + ('    ' if q['passed'] else ' FAIL'):>15}"
                        for q in qs)
        both = {b: all(qs[k]["passed"] for k in freq if qs[k]["basis"] == b)
                for b in ("simulated", "linear")}
        lines.append(f"{row['label'][:31]:<31}{cells} {'yes' if both['simulated'] else 'no':>9} "
                     f"{'yes' if both['linear'] else 'no':>9} {'yes' if row['passed'] else 'no':>4}")
    return "\n".join(lines)


def format_log_result(res: dict) -> str:
    """The result of ``analysis.fcr.logs.evaluate`` as text."""
    lines = [f"govjax fcr evaluate: {res['product'].upper()} {res['test']} test from "
             f"{len(res['files'])} log(s); bp {res['bp']:g}; T_FME {res['t_fme_s']:g} s", ""]
    for r in res["requirements"]:
        lim = (f"{r['limit'][0]:g}..{r['limit'][1]:g}" if r["relation"] == "in"
               else f"{r['relation']} {r['limit']:.4g}")
        lines.append(f"{r['id']:<8} {r['name'][:48]:<48} {r['value']:>9.4f} {lim:>12} "
                     f"{'PASS' if r['passed'] else 'FAIL':>6} {r['margin']:>+9.4f}  {r['source']}")
    for row in res.get("sine_tests", []):
        lines.append(f"  T {row['period_s']:>6.1f} s: |F| {row['gain']:.4f}, phase "
                     f"{row['phase_deg']:.1f} deg, Req. 10 ratio {row['linearity']:.3f}")
    lines += [""] + ([f"logging rule broken: {m}" for m in res["logging"]]
                     or ["logging rules (sampling rate, 5 mHz resolution): met"])
    lines.append(f"logged test: {'PASSES' if res['passed'] else 'FAILS'}")
    return "\n".join(lines)
