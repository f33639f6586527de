"""The smooth damage proxy (``indicators.damage_proxy_step``) and the tuner's wear objectives:
M = 1 gives half the travel; on a clean sine (every leg a half cycle) it equals the exact
rainflow damage sum (``rainflow`` package) for M = 3 and 5; ``--objective`` and
``--max-minutes-outside`` parse and reach the results."""

import json

import numpy as np
import pytest
import rainflow

from govjax import GovernorParams as P, Mechanics, Numerics
from govjax.analysis import tuning as T
from govjax.analysis.tuning.objective import Objective, parse_objective
from govjax.cli import main
from govjax.sim.drivers import simulate_gvo

from helpers import simulate

IDEAL = Mechanics(ty=0.1, by=0.0, td=0.0)
NU = Numerics(dt=0.05, input_interp="linear")


def sine(minutes, amplitude=0.00035, period=60.0):
    t = np.arange(0, minutes * 60 + 1.0)
    return amplitude * np.sin(2 * np.pi * t / period)


def test_proxy_m1_is_half_the_smooth_travel():
    df = sine(5) + 1e-4 * np.sin(np.arange(301) * 0.37)
    r = simulate(df, P(kp=2.0), numerics=NU, mode="smooth", temperature=1e-6,
                 damage_exponent=1.0, closed_loop=False)
    assert r.damage_proxy == pytest.approx(0.5 * r.distance_pu, rel=1e-12)


@pytest.mark.parametrize("m", [3.0, pytest.param(5.0, marks=pytest.mark.slow)])
def test_proxy_equals_rainflow_on_a_clean_sine(m):
    df = sine(5)
    p = P(kp=2.0, ki=0.8)
    r = simulate(df, p, numerics=NU, mech=IDEAL, mode="smooth", temperature=1e-7,
                 damage_exponent=m, closed_loop=False)
    y = np.concatenate([[0.0], np.asarray(simulate_gvo(df, p, numerics=NU, mech=IDEAL))])
    exact = sum(c[2] * c[0] ** m for c in rainflow.extract_cycles(y))
    assert r.damage_proxy == pytest.approx(exact, rel=0.01)


def test_objective_parsing():
    assert parse_objective("distance") == Objective()
    assert parse_objective("amount").key == "movements"
    o = parse_objective("damage:3")
    assert (o.kind, o.exponent, o.key, o.index) == ("damage", 3.0, "damage_sum_m3", 3)
    for bad in ("damage", "damage:0.5", "damage:x", "travel"):
        with pytest.raises(ValueError, match="distance, amount or damage:M"):
            parse_objective(bad)
    with pytest.raises(ValueError, match="must be >= 0"):
        T.Constraints(max_minutes_outside=-1).validate()


@pytest.mark.slow
def test_cli_tune_damage_objective_and_minutes_bound(capsys):
    rc = main(["tune", "--days", "0.05", "--max-freq-std", "default", "--params", "kp,ki",
               "--iterations", "4", "--dt", "0.05", "--proxy-days", "all", "--objective",
               "damage:3", "--max-minutes-outside", "1000", "--json", "--no-progress"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["objective"] == "damage_sum_m3"
    assert res["default"]["damage_sum_m3"] > 0 and res["damage_sum_m3"] > 0
    assert res["freq_minutes_outside_band"] >= 0
    assert res["constraints"]["minutes_outside"]["ok"]
    assert main(["tune", "--days", "0.05", "--max-freq-std", "default", "--objective",
                 "damage:x", "--no-progress"]) == 2
    assert "--objective" in capsys.readouterr().err
