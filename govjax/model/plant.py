"""A real unit's plant: its settings in service and its constants, read from a TOML file
(docs/plant.md).

A plant file has five optional tables; every missing key keeps the paper's value (Tables 1-2)::

    [unit]      name, rated_mw
    [settings]  kp, ki, bp, tf, dead_zone, floating_dead_zone   (in service when measured)
    [actuator]  ty_s, backlash_pu, delay_s
    [turbine]   tw_s, k_pu
    [grid]      m_s, d_pu, tp_s

``read_plant`` reads one (``tomllib``, standard library) and refuses unknown tables and keys,
wrong types and values out of range with one line naming the key, the file and its line;
``plant_to_toml`` writes one back (it round-trips exactly); ``plant_dict`` is the ``plant``
object of every JSON result; ``with_overrides`` applies the command-line flags for one run.

The actuator constants are a ``Mechanics`` and the turbine and grid constants a ``GridParams``,
so a simulation takes ``mech=plant.actuator, grid=plant.grid``; the in-service settings are
the grid inverse's reference governor.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from typing import NamedTuple, Optional

from .governor import DEFAULT_SETTINGS, GovernorParams, Mechanics
from .grid import GridParams

DEFAULT_SOURCE = "Table 1-2"
"""The ``source`` of a plant that no file gave: the paper's Tables 1 and 2."""


class PlantError(ValueError):
    """A plant file or flag that cannot be used; the message is one line naming the key, the
    file and the line (or the flag)."""


class Unit(NamedTuple):
    """Which unit the plant file describes (not used by the model; carried into every result)."""

    name: str = ""
    """Name of the unit, e.g. "G1"; the paper names none."""
    rated_mw: Optional[float] = None
    """Rated power [MW]; the paper gives none (None)."""


class Plant(NamedTuple):
    """The plant a command simulates: the unit, its settings in service, its constants."""

    unit: Unit = Unit()
    """The unit's name and rating."""
    settings: GovernorParams = DEFAULT_SETTINGS
    """Settings in service when the frequency was measured: the grid inverse's reference
    governor, and the default of the settings under study (Table 1)."""
    actuator: Mechanics = Mechanics()
    """Servo lag T_y [s], backlash B_y [pu of stroke], delay T_d [s] (Table 1)."""
    grid: GridParams = GridParams()
    """Turbine K [pu], T_w [s] and grid M [s], D [pu], t_p [s] (Table 2)."""
    source: str = DEFAULT_SOURCE
    """The file read, or "Table 1-2"."""
    overrides: tuple = ()
    """(file key, flag) pairs for the values a command-line flag changed, e.g.
    ("actuator.ty_s", "--ty")."""


DEFAULT_PLANT = Plant()


class _Key(NamedTuple):
    part: str        # field of Plant
    field: str       # field of that part
    unit: str        # for comments and messages
    lo: float        # lower bound
    lo_open: bool    # True: value > lo; False: value >= lo
    hi: float        # upper bound (inclusive)
    doc: str         # comment in the written file


# file layout: table -> key -> where it goes and what it may be. Upper bounds are sanity
# limits (a value beyond one is a unit mistake, e.g. percent for pu).
KEYS = {
    "unit": {
        "name": _Key("unit", "name", "", 0, False, 0, "name of the unit"),
        "rated_mw": _Key("unit", "rated_mw", "MW", 0, True, 1e5, "rated power"),
    },
    "settings": {
        "kp": _Key("settings", "kp", "pu/pu", 0, False, 1e3, "proportional gain Kp"),
        "ki": _Key("settings", "ki", "1/s", 0, True, 1e3, "integral gain Ki"),
        "bp": _Key("settings", "bp", "pu/pu", 0, True, 1.0, "permanent droop bp"),
        "tf": _Key("settings", "tf", "s", 0, False, 1e3,
                   "linear filter time constant Tf (0 = off)"),
        "dead_zone": _Key("settings", "dead_zone", "pu of 50 Hz", 0, False, 0.01,
                          "dead-zone half width (0 = off; 0.0001 = +-5 mHz)"),
        "floating_dead_zone": _Key("settings", "floating_dead_zone", "pu of 50 Hz", 0, False,
                                   0.01, "floating-dead-zone total width (0 = off)"),
    },
    "actuator": {
        "ty_s": _Key("actuator", "ty", "s", 0, True, 100.0, "servo-motor lag Ty"),
        "backlash_pu": _Key("actuator", "by", "pu of stroke", 0, False, 0.1,
                            "backlash, total band width By"),
        "delay_s": _Key("actuator", "td", "s", 0, False, 10.0, "pure delay Td"),
    },
    "turbine": {
        "tw_s": _Key("grid", "tw", "s", 0, True, 100.0, "water time constant Tw"),
        "k_pu": _Key("grid", "k", "pu", 0, True, 100.0,
                     "plant gain K of the lumped system (Table 2: 10 x bp = 0.4)"),
    },
    "grid": {
        "m_s": _Key("grid", "m", "s", 0, True, 1e3, "system inertia M (2 H)"),
        "d_pu": _Key("grid", "d", "pu", 0, True, 100.0, "load damping D"),
        "tp_s": _Key("grid", "tp", "s", 0, True, 10.0,
                     "noise pole of the grid inverse tp (not in Table 2)"),
    },
}

TABLE_DOCS = {
    "unit": "the unit this file describes",
    "settings": "governor settings in service when the frequency was measured",
    "actuator": "servo motor, backlash and delay of the guide-vane actuator",
    "turbine": "hydro turbine P(s) = K (1 - Tw s) / (1 + 0.5 Tw s)",
    "grid": "lumped power system G(s) = 1 / (M s + D)",
}

# command-line flag -> file key (``with_overrides`` keyword = flag without -- and with _)
FLAGS = {
    "--ty": "actuator.ty_s", "--by": "actuator.backlash_pu", "--td": "actuator.delay_s",
    "--tw": "turbine.tw_s", "--turbine-k": "turbine.k_pu", "--grid-m": "grid.m_s",
    "--grid-d": "grid.d_pu",
}


def _key_line(text: str, table: str, key: Optional[str]) -> int:
    """Line number (1-based) of ``key`` in ``[table]`` of a TOML text (of the table's header when
    ``key`` is None); dotted (``table.key = ``) and inline-table forms are found too; 1 when
    nothing matches."""
    header = re.compile(r"^\s*\[\s*([A-Za-z0-9_\-\"' .]+?)\s*\]")
    current = ""
    kq = None if key is None else r"""["']?""" + re.escape(key) + r"""["']?"""
    tq = r"""["']?""" + re.escape(table) + r"""["']?"""
    for i, line in enumerate(text.splitlines(), 1):
        m = header.match(line)
        if m:
            current = m.group(1).strip("\"' ")
            if key is None and current == table:
                return i
            continue
        if key is None:
            if current == "" and re.match(rf"^\s*{tq}\s*[.=]", line):
                return i
            continue
        if current == table and re.match(rf"^\s*{kq}\s*=", line):
            return i
        if current == "" and (re.match(rf"^\s*{tq}\s*\.\s*{kq}\s*=", line)
                              or re.match(rf"^\s*{tq}\s*=.*\b{re.escape(key)}\s*=", line)):
            return i
    return 1


def _suggest(word: str, choices) -> str:
    m = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {m[0]!r}?)" if m else ""


def _bounds_text(k: _Key) -> str:
    lo = f"> {k.lo:g}" if k.lo_open else f">= {k.lo:g}"
    return f"{lo} and <= {k.hi:g} {k.unit}".rstrip()


def check_value(table: str, key: str, value, label: Optional[str] = None) -> object:
    """The value of ``[table] key`` as the model takes it (float, or str for the name); raises
    PlantError (naming ``label``, default "[table] key", without a place) for a wrong type or a
    value out of range."""
    k = KEYS[table][key]
    label = label or f"[{table}] {key}"
    if k.field == "name":
        if not isinstance(value, str):
            raise PlantError(f"{label} must be a string in quotes, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PlantError(f"{label} must be a number [{k.unit}], got "
                         f"{type(value).__name__} {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v > k.lo if k.lo_open else v >= k.lo) and v <= k.hi
    if not ok:
        raise PlantError(f"{label} = {value!r} is out of range: must be "
                         f"{_bounds_text(k)} ({k.doc})")
    return v


def _build(values: dict, source: str) -> Plant:
    """A Plant from {(table, key): checked value}; missing keys keep Table 1-2."""
    parts = {"unit": Unit()._asdict(), "settings": DEFAULT_SETTINGS._asdict(),
             "actuator": Mechanics()._asdict(), "grid": GridParams()._asdict()}
    for (table, key), v in values.items():
        k = KEYS[table][key]
        parts[k.part][k.field] = v
    return Plant(Unit(**parts["unit"]), GovernorParams(**parts["settings"]),
                 Mechanics(**parts["actuator"]), GridParams(**parts["grid"]), source, ())


def parse_plant(text: str, source: str = "<text>") -> Plant:
    """A Plant from the text of a plant file; ``source`` names it in messages and results."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"line (\d+)", str(e))
        line = getattr(e, "lineno", None) or (int(m.group(1)) if m else 1)
        raise PlantError(f"{source}:{line}: not a valid TOML file: {e}") from None
    values = {}
    for table, body in data.items():
        if table not in KEYS:
            owner = [t for t, ks in KEYS.items() if table in ks]
            hint = (f" (put it under [{owner[0]}])" if owner else _suggest(table, KEYS)
                    or f"; tables are {', '.join(f'[{t}]' for t in KEYS)}")
            raise PlantError(f"{source}:{_key_line(text, table, None)}: unknown "
                             f"{'key' if owner else 'table'} {table!r}{hint}")
        if not isinstance(body, dict):
            raise PlantError(f"{source}:{_key_line(text, table, None)}: {table!r} must be a "
                             f"table [{table}], got {body!r}")
        for key, v in body.items():
            line = _key_line(text, table, key)
            if key not in KEYS[table]:
                raise PlantError(f"{source}:{line}: unknown key {key!r} in [{table}]"
                                 + (_suggest(key, KEYS[table])
                                    or f"; keys are {', '.join(KEYS[table])}"))
            try:
                values[(table, key)] = check_value(table, key, v)
            except PlantError as e:
                raise PlantError(f"{source}:{line}: {e}") from None
    return _build(values, source)


def read_plant(path) -> Plant:
    """The plant of a TOML file (docs/plant.md); PlantError (one line: key, file, line) for a
    file that cannot be used, OSError for one that cannot be read. ``path``: the file (a str
    or path-like; UTF-8 text); missing keys keep the paper's values."""
    with open(path, "rb") as fh:
        raw = fh.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise PlantError(f"{path}:{line}: a plant file must be UTF-8 text") from None
    return parse_plant(text, str(path))


def file_values(plant: Plant) -> dict:
    """{table: {key: value}} of a plant in the file's names and units (None: not given)."""
    return {table: {key: getattr(getattr(plant, k.part), k.field) for key, k in keys.items()}
            for table, keys in KEYS.items()}


def _toml_value(v) -> str:
    if isinstance(v, str):
        out = []
        for ch in v:
            if ch in '"\\':
                out.append("\\" + ch)
            elif ord(ch) < 0x20 or ord(ch) == 0x7F:
                out.append(f"\\u{ord(ch):04x}")
            else:
                out.append(ch)
        return '"' + "".join(out) + '"'
    return repr(float(v))  # shortest repr: reads back to the same float


def plant_to_toml(plant: Plant) -> str:
    """The plant as a commented plant file (every key, with its unit); ``parse_plant`` of the
    text gives back the same constants, settings and unit."""
    lines = [f"# govjax plant file (docs/plant.md); from {plant.source}",
             "# missing keys keep the paper's values (Yang et al. 2016, Tables 1-2)"]
    if plant.overrides:
        lines.append("# changed by flags: " + ", ".join(f"{k} ({f})" for k, f in plant.overrides))
    for table, vals in file_values(plant).items():
        lines += ["", f"[{table}]  # {TABLE_DOCS[table]}"]
        for key, v in vals.items():
            if v is None:
                continue
            k = KEYS[table][key]
            unit = f" [{k.unit}]" if k.unit else ""
            lines.append(f"{key} = {_toml_value(v)}  # {k.doc}{unit}")
    return "\n".join(lines) + "\n"


def plant_dict(plant: Plant) -> dict:
    """The ``plant`` object of a JSON result: every value used and where it came from."""
    v = file_values(plant)
    d = {"source": plant.source, "unit": v["unit"], "settings_in_service": v["settings"],
         "actuator": v["actuator"], "turbine": v["turbine"], "grid": v["grid"]}
    if plant.overrides:
        d["overrides"] = dict(plant.overrides)
    return d


def plant_from_dict(d: dict) -> Plant:
    """The Plant of a ``plant_dict`` (e.g. the ``plant`` object of a JSON result)."""
    tables = {"unit": d.get("unit", {}), "settings": d.get("settings_in_service", {}),
              "actuator": d.get("actuator", {}), "turbine": d.get("turbine", {}),
              "grid": d.get("grid", {})}
    values = {}
    for table, body in tables.items():
        for key, v in body.items():
            if key not in KEYS[table]:
                raise PlantError(f"unknown key {key!r} in {table!r} of the plant object")
            if v is not None:
                values[(table, key)] = check_value(table, key, v)
    p = _build(values, d.get("source", DEFAULT_SOURCE))
    return p._replace(overrides=tuple(d.get("overrides", {}).items()))


class PlantConstants(NamedTuple):
    """A plant as the simulators take it: numbers only, every field traced (a new value does
    not recompile; gradients flow through them; plants stack and batch like settings)."""

    reference: GovernorParams = DEFAULT_SETTINGS
    """Settings in service when the frequency was measured: the grid inverse's reference
    governor."""
    actuator: Mechanics = Mechanics()
    """Servo lag T_y [s], backlash B_y [pu of stroke], delay T_d [s] (Table 1)."""
    grid: GridParams = GridParams()
    """Turbine K [pu], T_w [s] and grid M [s], D [pu], t_p [s] (Table 2)."""


def turbine_of(plant, ideal: bool = False):
    """The unit's own turbine (``model.turbine.HydroTurbine``, static gain 1: the FCR tests'
    normalisation) with the plant's water time constant; ``ideal``: Tw = 0 (dP = dY)."""
    from .turbine import HydroTurbine

    return HydroTurbine(tw=0.0 if ideal else float(constants_of(plant).grid.tw))


def constants_of(plant) -> PlantConstants:
    """The ``PlantConstants`` of a ``Plant`` (or the constants themselves); TypeError naming
    the fix for anything else. ``plant``: a ``Plant`` (its settings in service become the
    ``reference``, with its actuator and grid) or a ``PlantConstants`` (returned as it is)."""
    if isinstance(plant, PlantConstants):
        return plant
    if isinstance(plant, Plant):
        return PlantConstants(plant.settings, plant.actuator, plant.grid)
    raise TypeError(f"plant must be a govjax Plant (read_plant(FILE), or Plant()) or "
                    f"PlantConstants, got {type(plant).__name__}")


def with_overrides(plant: Plant, **flags) -> Plant:
    """The plant with command-line values for one run: keywords ty, by, td, tw, turbine_k,
    grid_m, grid_d (None: keep the file's). Each value that differs from the file's is listed
    in ``overrides``; a value out of range raises PlantError naming the flag.

    ``plant``: the plant the flags change; ``flags``: ``ty`` (servo lag Ty [s]), ``by``
    (backlash By [pu of stroke]), ``td`` (delay Td [s]), ``tw`` (water time constant Tw [s]),
    ``turbine_k`` (plant gain K [pu]), ``grid_m`` (inertia M [s]), ``grid_d`` (damping D
    [pu]); an unknown keyword raises TypeError."""
    known = {f[2:].replace("-", "_"): f for f in FLAGS}
    values = {(t, k): v for t, kv in file_values(plant).items() for k, v in kv.items()
              if v is not None}
    over = dict(plant.overrides)
    for name, value in flags.items():
        if name not in known:
            raise TypeError(f"with_overrides: unknown constant {name!r}; one of {sorted(known)}")
        if value is None:
            continue
        flag = known[name]
        table, key = FLAGS[flag].split(".")
        v = check_value(table, key, value, label=f"{flag} ({table}.{key})")
        if v != values.get((table, key)):
            values[(table, key)] = v
            over[f"{table}.{key}"] = flag
    return _build(values, plant.source)._replace(overrides=tuple(over.items()))
