"""``govjax reproduce``: the paper's Table 3 or 4 beside the paper."""

from __future__ import annotations

import json
import os
import sys

from .._json import jsonable
from .. import defaults as D
from .options import (add_data_options, add_force_option, add_numerics_options, add_plant_options,
                      check_outputs, emit, study_from)


def register(sub, common) -> None:
    p = sub.add_parser("reproduce", help="the paper's Table 3 or 4 side by side with the paper")
    p.add_argument("--table", type=int, choices=[3, 4], required=True)
    p.add_argument("--out", metavar="DIR", help="write tableN.md, tableN.json and tableN.png here")
    add_data_options(p), add_numerics_options(p, threshold=D.PAPER_THRESHOLD_PU), common(p)
    add_plant_options(p), add_force_option(p)
    p.set_defaults(func=run)


def run(args):
    from ..model.plant import plant_dict
    from ..paper import reproduce
    from ..report.figures import table_chart
    from ..report.tables import markdown

    check_outputs(args, dirs={"--out": (args.out, [f"table{args.table}{x}"
                                                   for x in (".md", ".json", ".png")])})
    study = study_from(args)
    unstable = reproduce.unstable_rows(args.table, study)
    for u in unstable:        # simulated all the same (the table is the paper's), but said
        print(f"govjax reproduce: warning: {u['message']}; its row is marked 'stable': false",
              file=sys.stderr)
    res = reproduce.reproduce_table(args.table, study, progress=args.progress,
                                    unstable=[u["row"] for u in unstable])
    res["unstable_rows"] = unstable
    res["data"] = study.summary()
    res["plant"] = plant_dict(study.plant)
    md = markdown(res)
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        stem = os.path.join(args.out, f"table{args.table}")
        with open(stem + ".md", "w") as fh:
            fh.write(md)
        with open(stem + ".json", "w") as fh:
            json.dump(jsonable(res), fh, indent=2)
        from ..report.text import period_text

        table_chart(res, stem + ".png", period=period_text(study.record.start,
                                                            study.duration_s))
        res["files"] = [stem + ".md", stem + ".json", stem + ".png"]
    emit(args, res, md + (f"\nwrote {', '.join(res['files'])}" if args.out else ""))
    return res
