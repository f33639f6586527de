"""The plant file: reading, writing, errors naming key, file and line, flags' overrides."""

import re
from pathlib import Path

import pytest

from govjax.model.governor import GovernorParams, Mechanics
from govjax.model.grid import GridParams
from govjax.model.plant import (DEFAULT_PLANT, KEYS, Plant, PlantError, Unit, parse_plant,
                                plant_dict, plant_from_dict, plant_to_toml, read_plant,
                                PlantConstants, constants_of, with_overrides)

PLANTS = Path(__file__).resolve().parents[2] / "data" / "plants"

ODD = Plant(Unit('G7 "east" \\ Ålvik', 87.5),
            GovernorParams(kp=0.1 + 0.2, ki=1 / 3, bp=0.06, tf=2.5, dead_zone=1e-5,
                           floating_dead_zone=0.0004),
            Mechanics(ty=0.3141592653589793, by=3e-4, td=0.0),
            GridParams(k=0.55, tw=2.25, m=8.7, d=1.1, tp=0.05), "odd.toml", ())


def errors_of(text, name="unit.toml"):
    with pytest.raises(PlantError) as e:
        parse_plant(text, name)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def test_an_empty_file_is_the_paper_plant():
    assert parse_plant("", "empty.toml") == DEFAULT_PLANT._replace(source="empty.toml")
    p = DEFAULT_PLANT
    assert (p.actuator.ty, p.actuator.by, p.actuator.td) == (0.25, 0.00029, 0.097)
    assert (p.grid.k, p.grid.tw, p.grid.m, p.grid.d, p.grid.tp) == (0.4, 1.5, 13.0, 0.5, 0.1)
    assert p.settings == GovernorParams(1.0, 5 / 12, 0.04, 0.0, 0.0, 0.0)
    assert p.source == "Table 1-2"


def test_written_file_reads_back_to_the_same_plant():
    for p in (DEFAULT_PLANT, ODD):
        text = plant_to_toml(p)
        back = parse_plant(text, p.source)
        assert back == p
    # bit for bit: 0.1 + 0.2 is not 0.3
    assert parse_plant(plant_to_toml(ODD)).settings.kp == 0.30000000000000004
    assert "# servo-motor lag Ty [s]" in plant_to_toml(ODD)


def test_plant_dict_layout_and_back():
    d = plant_dict(ODD)
    assert list(d) == ["source", "unit", "settings_in_service", "actuator", "turbine", "grid"]
    assert d["actuator"] == {"ty_s": ODD.actuator.ty, "backlash_pu": 3e-4, "delay_s": 0.0}
    assert d["turbine"] == {"tw_s": 2.25, "k_pu": 0.55}
    assert d["grid"] == {"m_s": 8.7, "d_pu": 1.1, "tp_s": 0.05}
    assert d["settings_in_service"]["ki"] == 1 / 3
    assert plant_from_dict(d) == ODD


def test_the_example_files():
    paper = read_plant(PLANTS / "paper.toml")
    assert paper._replace(unit=Unit(), source="Table 1-2") == DEFAULT_PLANT
    worn = read_plant(PLANTS / "worn_unit_low_inertia.toml")
    assert worn.actuator == Mechanics(ty=0.5, by=0.0009, td=0.15)
    assert worn.grid == GridParams(k=0.4, tw=1.8, m=9.0, d=0.5, tp=0.1)
    assert worn.settings == GovernorParams(kp=2.0, ki=10 / 12)
    assert worn.unit.rated_mw == 120.0


def test_typo_in_a_key_names_key_file_and_line():
    msg = errors_of("# my unit\n[actuator]\nty_s = 0.3\nbacklash = 0.001\n")
    assert msg.startswith("unit.toml:4: ")
    assert "'backlash'" in msg and "[actuator]" in msg and "'backlash_pu'" in msg


def test_negative_lag_names_key_file_and_line():
    msg = errors_of("[turbine]\ntw_s = 1.5\n\n[actuator]\n  ty_s = -0.25  # s\n")
    assert msg.startswith("unit.toml:5: ") and "ty_s" in msg and "-0.25" in msg and "> 0" in msg


def test_wrong_type_names_key_file_and_line():
    msg = errors_of('[grid]\nm_s = "13"\n')
    assert msg.startswith("unit.toml:2: ") and "m_s" in msg and "number" in msg
    assert errors_of("[unit]\nname = 7\n").startswith("unit.toml:2: ")
    assert "number" in errors_of("[settings]\nkp = true\n")


def test_unknown_table_and_keys_outside_tables():
    msg = errors_of("[unit]\nname = 'G1'\n[actuatr]\nty_s = 1.0\n")
    assert msg.startswith("unit.toml:3: ") and "'actuatr'" in msg and "'actuator'" in msg
    msg = errors_of("# settings\nkp = 2.0\n")
    assert msg.startswith("unit.toml:2: ") and "[settings]" in msg


def test_dotted_keys_and_the_same_key_in_another_table():
    # m_s appears in a comment and in [grid]: the line is the one that sets it in [grid]
    text = "# m_s = inertia\n[actuator]\nty_s = 0.3\n[grid]\nd_pu = 0.5\nm_s = 0.0\n"
    assert errors_of(text).startswith("unit.toml:6: ")
    assert errors_of("unit.name = 'a'\nactuator.delay_s = -1\n").startswith("unit.toml:2: ")


def test_toml_syntax_error_names_file_and_line():
    msg = errors_of("[actuator]\nty_s = 0.3\nbacklash_pu = \n")
    assert msg.startswith("unit.toml:3: ") and "TOML" in msg


def test_out_of_range_values():
    for text in ("[settings]\nbp = 0\n", "[settings]\ndead_zone = 0.05\n",
                 "[actuator]\nbacklash_pu = -1e-4\n", "[grid]\nd_pu = 0\n",
                 "[unit]\nrated_mw = -5\n", "[actuator]\ndelay_s = nan\n"):
        assert errors_of(text).startswith("unit.toml:2: ")
    # bounds hold as written: zero delay and zero backlash are allowed
    p = parse_plant("[actuator]\ndelay_s = 0\nbacklash_pu = 0\n")
    assert p.actuator.td == 0.0 and p.actuator.by == 0.0


def test_every_key_is_read(tmp_path):
    text = plant_to_toml(ODD)
    f = tmp_path / "odd.toml"
    f.write_text(text, encoding="utf-8")
    p = read_plant(f)
    assert p._replace(source="odd.toml") == ODD
    n_keys = sum(len(k) for k in KEYS.values())
    assert sum(1 for line in text.splitlines() if re.match(r"^[a-z_]+ = ", line)) == n_keys


def test_overrides_record_the_changed_values_only():
    p = with_overrides(DEFAULT_PLANT, ty=0.5, by=0.00029, td=None, grid_m=9.0, turbine_k=0.8)
    assert p.actuator == Mechanics(ty=0.5, by=0.00029, td=0.097)
    assert p.grid == GridParams(k=0.8, m=9.0)
    assert dict(p.overrides) == {"actuator.ty_s": "--ty", "grid.m_s": "--grid-m",
                                 "turbine.k_pu": "--turbine-k"}
    assert plant_dict(p)["overrides"]["grid.m_s"] == "--grid-m"
    assert "overrides" not in plant_dict(DEFAULT_PLANT)
    with pytest.raises(PlantError, match=r"--grid-d .*> 0"):
        with_overrides(DEFAULT_PLANT, grid_d=-0.5)
    with pytest.raises(TypeError):
        with_overrides(DEFAULT_PLANT, mass=3.0)


def test_the_plant_in_the_one_form_the_simulators_take():
    c = constants_of(ODD)
    assert c.actuator is ODD.actuator and c.grid is ODD.grid and c.reference == ODD.settings
    assert constants_of(DEFAULT_PLANT) == PlantConstants()
    assert constants_of(c) is c
    with pytest.raises(TypeError, match="Plant"):
        constants_of(dict(mech=ODD.actuator))
