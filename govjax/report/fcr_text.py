"""Text output of ``govjax fcr``: one setting's requirements and sine tests, and the table of
margins over the paper's settings (``analysis.fcr.assess`` / ``paper_summary``)."""

from __future__ import annotations

from ..analysis.fcr import FcrReport, product


def format_report(rep: FcrReport) -> str:
    """The report of ``assess`` as text: settings, capacity, requirements, sine tests, verdict."""
    pr = product(rep.product)
    p = rep.params
    lines = [
        f"govjax fcr: {pr.name.upper()} prequalification check (Nordic FCR technical requirements, "
        "2023, rev. 2025-03-28)",
        f"settings: Kp {float(p.kp):g}, Ki {float(p.ki):.4g} 1/s, bp {float(p.bp):g}, "
        f"Tf {float(p.tf):g} s, dead zone {float(p.dead_zone):g} pu, floating dead zone "
        f"{float(p.floating_dead_zone):g} pu; Ty {rep.mech.ty:g} s, By {rep.mech.by:g} pu, "
        f"Td {rep.mech.td:g} s; turbine {rep.turbine.as_dict()}; dt {rep.dt:g} s",
        f"capacity dP_ss,theoretical = ({pr.df_fcr_hz:g} Hz / 50) / bp = "
        f"{float(pr.capacity_pu(p.bp)):.4g} pu of rated power",
        "",
        f"{'requirement':<8} {'what':<48} {'basis':<10} {'value':>9} {'limit':>12} "
        f"{'result':>6} {'margin':>9}",
    ]
    for r in rep.requirements:
        if r.relation == "in":
            lim = f"{r.limit[0]:g}..{r.limit[1]:g}"
        else:
            lim = f"{r.relation} {r.limit:.4g}"
        lines.append(f"{r.id:<8} {r.name:<48} {r.basis:<10} {r.value:>9.4f} {lim:>12} "
                     f"{'PASS' if r.passed else 'FAIL':>6} {r.margin:>+9.4f}")
    if rep.sine is not None:
        lines += ["", "sine tests: normalised unit response F (simulated | linear, no backlash)",
                  f"{'T [s]':>7} {'|F| sim':>9} {'phase sim':>10} {'|F| lin':>9} {'phase lin':>10}"]
        for T, g, ph, gl, pl in zip(rep.sine["periods"], rep.sine["gain"], rep.sine["phase_deg"],
                                    rep.linear["gain_at_periods"],
                                    rep.linear["phase_deg_at_periods"]):
            lines.append(f"{T:>7.0f} {g:>9.4f} {ph:>9.1f}d {gl:>9.4f} {pl:>9.1f}d")
    verdict = "PASSES" if rep.passed else "FAILS"
    lines += ["", f"simulated tests: {pr.name.upper()} {verdict}"]
    return "\n".join(lines)


def format_summary(rows, prod="fcr-n") -> str:
    """The margins of ``paper_summary`` as a text table (one row per setting)."""
    pr = product(prod)
    reqs = rows[0]["requirements"]

    def head(q):
        b = "sim" if q["basis"] == "simulated" else "lin"
        extra = ""
        if q["id"] == "Req. 1":
            extra = " " + q["name"].split(" at ")[-1].split()[0]
        elif q["id"] == "Req. 4":
            extra = " P" if "power" in q["name"] else " E"
        return f"{q['id']}{extra} {b}"

    freq = [k for k, q in enumerate(reqs) if q["id"] in ("Req. 8", "Req. 9")]
    lines = [f"{pr.name.upper()}: margins (pass: >= 0; Req. 9 strictly > 0); 'both' = Req. 8 and "
             "Req. 9 (FCR-N) pass", f"{'setting':<31}" + "".join(f" {head(q):>15}" for q in reqs)
             + f" {'both sim':>9} {'both lin':>9}"]
    for row in rows:
        qs = row["requirements"]
        cells = "".join(f" {format(q['margin'], '+.3f') + ('    ' if q['passed'] else ' FAIL'):>15}"
                        for q in qs)
        both = {b: all(qs[k]["passed"] for k in freq if qs[k]["basis"] == b)
                for b in ("simulated", "linear")}
        lines.append(f"{row['label'][:31]:<31}{cells} {'yes' if both['simulated'] else 'no':>9} "
                     f"{'yes' if both['linear'] else 'no':>9}")
    return "\n".join(lines)
