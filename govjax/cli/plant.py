"""``govjax plant show``: the effective plant (a plant file and the flags' overrides)."""

from __future__ import annotations

from .options import add_force_option, check_outputs
from .options import add_plant_options, add_settings_options, emit, plant_from, settings_from


def with_settings_overrides(plant, settings):
    """The plant with ``settings`` (those of the command line) in service; each setting that
    differs from the file's is listed in ``overrides`` as ``settings.KEY`` -> ``--flag``."""
    over = dict(plant.overrides)
    for k in settings._fields:
        if getattr(settings, k) != getattr(plant.settings, k):
            over[f"settings.{k}"] = "--" + k.replace("_", "-")
    return plant._replace(settings=settings, overrides=tuple(over.items()))


def run(args):
    from ..model.plant import plant_dict, plant_to_toml

    check_outputs(args, files={"--out": args.out})
    plant = plant_from(args)
    plant = with_settings_overrides(plant, settings_from(args, plant))  # --kp ... override
    res = plant_dict(plant)
    text = plant_to_toml(plant)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)
        res["files"] = [args.out]
        text = f"wrote {args.out}"
    emit(args, res, text.rstrip("\n"))
    return res


def register(sub, common) -> None:
    p = sub.add_parser("plant", help="the plant simulated: settings in service and the "
                                     "actuator, turbine and grid constants")
    psub = p.add_subparsers(dest="plant_command", required=True)
    q = psub.add_parser("show", help="print the effective plant (a plant file, without --json: "
                                     "usable as --plant FILE)")
    q.add_argument("--out", metavar="FILE.toml", help="write the plant file here")
    add_plant_options(q)
    add_settings_options(q)
    common(q), add_force_option(q)
    q.set_defaults(func=run, command="plant show")
