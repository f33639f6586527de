"""Calibration against GVO logs made by the independent plain loop (tests/sim/reference.py)
from hidden constants, with noise, 0.01 % quantisation, percent and an offset: the constants
are recovered and their 95 % intervals cover them; bad records are refused."""

import numpy as np
import pandas as pd
import pytest

from govjax.analysis import calibrate as cal
from govjax.data import DataError
from govjax.data.gvo import read_gvo
from govjax.data.readers import read_frequency as _read
from govjax.sim.study import Study
from govjax.model.governor import GovernorParams, Mechanics
from govjax.model.numerics import Numerics

from helpers import random_frequency
from sim.reference import simulate_reference

T0 = pd.Timestamp("2024-03-01 08:00", tz="UTC")


def read_frequency(path):
    """The Study of a frequency log (its reading decided once, as the command line does)."""
    return Study(_read(path), min_segment_s=0.0)
HIDDEN = dict(ty=0.40, by=0.0008, td=0.15)


def make_logs(seconds, *, hidden=HIDDEN, seed=7, noise_pu=2e-5, resolution_pu=1e-4,
              offset_pu=0.62, jump=None, settings=None):
    """(frequency [Hz] every 1 s, GVO [pu] every 0.2 s from the same start): the GVO the plain
    loop makes of the frequency with the ``hidden`` actuator constants, plus ``offset_pu``,
    white noise of ``noise_pu`` and quantised to ``resolution_pu``; ``jump`` = (t_s, pu): a
    setpoint change of pu from t_s on."""
    df = random_frequency(seconds, seed=seed)
    ref = simulate_reference(df, closed_loop=False, record=True, **hidden, **(settings or {}))
    y = offset_pu + np.asarray(ref["y_open"])
    y = y + noise_pu * np.random.default_rng(seed + 1).standard_normal(y.size)
    if jump is not None:
        y[int(jump[0] / 0.2):] += jump[1]
    y = np.round(y / resolution_pu) * resolution_pu
    return 50.0 * (1.0 + df), y


def write_logs(tmp_path, seconds, *, percent=True, gvo_start_s=0.0, **kw):
    """The two logs as CSV files with timestamps (GVO in percent, or pu); returns the paths."""
    hz, y = make_logs(seconds, **kw)
    tf = T0 + pd.to_timedelta(np.arange(hz.size), unit="s")
    fp = tmp_path / "frequency.csv"
    pd.DataFrame({"time": tf.strftime("%Y-%m-%dT%H:%M:%S.%fZ"), "frequency_hz": hz}).to_csv(
        fp, index=False, float_format="%.6f")
    tg = T0 + pd.to_timedelta(np.arange(y.size) * 0.2, unit="s")
    keep = (np.arange(y.size) * 0.2) >= gvo_start_s
    gp = tmp_path / "gvo.csv"
    v = y * 100 if percent else y
    pd.DataFrame({"time": tg[keep].strftime("%Y-%m-%dT%H:%M:%S.%fZ"),
                  "gvo_percent" if percent else "gvo_pu": v[keep]}).to_csv(
        gp, index=False, float_format="%.4f" if percent else "%.6f")
    return gp, fp


def _calibrate(gp, fp, names=("ty", "by", "td"), opt=cal.FitOptions(), settle_s=120.0):
    g, f = read_gvo(gp), read_frequency(fp)
    data = cal.align(g, f, settle_s=settle_s)
    return data, cal.calibrate(data, names, GovernorParams(), Mechanics(), Numerics(), opt)


def _check_recovered(res, hidden):
    fit, ci = res["fitted"], res["ci95"]
    assert fit["by"] == pytest.approx(hidden["by"], rel=0.10)
    assert fit["ty"] + fit["td"] == pytest.approx(hidden["ty"] + hidden["td"], rel=0.05)
    for k in ("ty", "td"):
        assert ci[k][0] <= hidden[k] <= ci[k][1], (k, ci[k], hidden[k])
    assert res["rms_residual_pu"] < 0.5 * res["rms_before_pu"]


def test_recovers_hidden_actuator_from_a_percent_log_with_offset(tmp_path):
    gp, fp = write_logs(tmp_path, 1500)
    data, res = _calibrate(gp, fp, opt=cal.FitOptions(starts=2, iterations=25))
    assert data.report["setpoint_jumps"] == 0 and data.n_segments == 1
    _check_recovered(res, HIDDEN)
    # the residual at the optimum is the noise and the quantisation, nothing more
    floor = np.sqrt(2e-5 ** 2 + 1e-4 ** 2 / 12)
    assert res["rms_residual_pu"] == pytest.approx(floor, rel=0.2)
    assert set(res["correlation"]["names"]) == {"ty", "by", "td"}
    m = np.asarray(res["correlation"]["matrix"])
    np.testing.assert_allclose(np.diag(m), 1.0, atol=1e-9)
    np.testing.assert_allclose(m, m.T, atol=1e-12)


@pytest.mark.slow
def test_recovers_two_hours_in_pu_across_a_setpoint_jump(tmp_path):
    hidden = dict(ty=0.18, by=0.0005, td=0.22)
    gp, fp = write_logs(tmp_path, 7200, percent=False, hidden=hidden, seed=11,
                        jump=(3000.0, 0.04))
    data, res = _calibrate(gp, fp, settle_s=300.0)
    assert data.report["setpoint_jumps"] == 1 and data.n_segments == 2
    _check_recovered(res, hidden)


def test_offsets_per_segment_are_removed_in_closed_form():
    r = np.array([1.0, 2.0, 3.0, 10.0, 12.0, 99.0])
    w = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 0.0])
    seg = np.array([0, 0, 0, 1, 1, 1])
    from govjax.analysis.alignment import centred_residual

    got = np.asarray(centred_residual(r, w, seg, 2))
    np.testing.assert_allclose(got, [-1.0, 0.0, 1.0, -1.0, 1.0, 0.0])


def test_effective_n_of_an_ar1_residual():
    rng = np.random.default_rng(0)
    e = rng.standard_normal(200_000)
    x = np.empty_like(e)
    x[0] = e[0]
    for i in range(1, e.size):
        x[i] = 0.6 * x[i - 1] + e[i]
    n, rho, n_eff = cal.effective_n(x, np.ones(x.size, bool))
    assert rho == pytest.approx(0.6, abs=0.01)
    assert n_eff == pytest.approx(200_000 * 0.4 / 1.6, rel=0.03)


def test_fit_driver_on_a_linear_model_matches_least_squares():
    """The driver around any residual function: on a linear model its optimum and intervals
    are ordinary least squares' (numpy lstsq, the textbook covariance, and a Newey-West
    sandwich written out as a double sum over sample pairs)."""
    import jax.numpy as jnp

    rng = np.random.default_rng(3)
    n = 300
    X = rng.standard_normal((n, 2))
    b = np.array([0.7, -0.3])
    z = X @ b + 0.05 * rng.standard_normal(n)

    def residual(theta, mode="smooth", temperature=0.0):
        return jnp.asarray(z) - jnp.asarray(X) @ theta

    fr = cal.fit(residual, [0.0, 0.0], [-2.0, -2.0], [2.0, 2.0],
                 cal.FitOptions(starts=2, iterations=30, gn_steps=3))
    ls, *_ = np.linalg.lstsq(X, z, rcond=None)
    np.testing.assert_allclose(fr.theta, ls, atol=1e-6)
    e = z - X @ ls
    A = np.linalg.inv(X.T @ X)
    mask = np.ones(n, bool)
    white = cal.uncertainty(["a", "b"], fr.theta, fr.residual, -X, 0, mask, lags=0)
    sd = np.sqrt(np.diag(e @ e / (n - 2) * A))
    assert [white["std"]["a"], white["std"]["b"]] == pytest.approx(sd, rel=1e-6)
    L = 7
    S = np.zeros((2, 2))
    for k in range(n):
        for j in range(max(0, k - L), min(n, k + L + 1)):
            S += (1 - abs(k - j) / (L + 1)) * np.outer(X[k] * e[k], X[j] * e[j])
    C = A @ S @ A * n / (n - 2)
    hac = cal.uncertainty(["a", "b"], fr.theta, fr.residual, -X, 0, mask, lags=L)
    assert [hac["std"]["a"], hac["std"]["b"]] == pytest.approx(np.sqrt(np.diag(C)), rel=1e-6)
    q = 1.9679  # Student's t, 97.5 %, ~300 degrees of freedom
    lo, hi = hac["ci95"]["a"]
    assert (hi - lo) / 2 == pytest.approx(q * np.sqrt(C[0, 0]), rel=2e-3)


def test_refuses_a_flat_gvo(tmp_path):
    hz, _ = make_logs(1200)
    gp = tmp_path / "flat.csv"
    t = T0 + pd.to_timedelta(np.arange(6000) * 0.2, unit="s")
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M:%S.%fZ"), "gvo": 62.0}).to_csv(gp, index=False)
    fp = tmp_path / "f.csv"
    pd.DataFrame({"time": (T0 + pd.to_timedelta(np.arange(hz.size), unit="s")).strftime(
        "%Y-%m-%dT%H:%M:%SZ"), "frequency_hz": hz}).to_csv(fp, index=False)
    with pytest.raises(DataError, match="does not move"):
        cal.align(read_gvo(gp), read_frequency(fp), settle_s=120)


@pytest.mark.parametrize("seconds,as_gvo,pattern", [
    (1200, "frequency", "looks like a frequency record"),   # the frequency file as GVO_FILE
    (600, "gvo", "at least 600 s"),                          # 480 s after the settling time
])
def test_refuses_a_frequency_file_and_a_record_too_short(tmp_path, seconds, as_gvo, pattern):
    gp, fp = write_logs(tmp_path, seconds)
    with pytest.raises(DataError, match=pattern):
        cal.align(read_gvo(fp if as_gvo == "frequency" else gp), read_frequency(fp),
                  settle_s=120)


def test_refuses_clocks_that_do_not_overlap(tmp_path):
    gp, fp = write_logs(tmp_path, 1200)
    g = read_gvo(gp)
    g = type(g)(g.y, g.interval_s, g.start + pd.Timedelta(hours=3), g.source, g.report)
    with pytest.raises(DataError, match="do not overlap") as e:
        cal.align(g, read_frequency(fp), settle_s=120)
    assert "\n" not in str(e.value) and "11:00" in str(e.value) and "08:00" in str(e.value)


def test_unknown_fit_name_is_refused(tmp_path):
    gp, fp = write_logs(tmp_path, 900)
    data = cal.align(read_gvo(gp), read_frequency(fp), settle_s=120)
    with pytest.raises(DataError, match="distinct names"):
        cal.calibrate(data, ["ty", "lag"], GovernorParams(), Mechanics(), Numerics())


def test_resolution_of_a_quantised_and_of_a_continuous_gvo():
    rng = np.random.default_rng(5)
    y = 0.6 + np.cumsum(rng.normal(0, 3e-4, 5000))
    assert cal.resolution(np.round(y / 1e-4) * 1e-4) == pytest.approx(1e-4, rel=1e-6)
    assert cal.resolution(y) == 0.0


def test_quantisation_covariance_is_the_spread_of_least_squares_refits():
    """On a linear model, the first-order quantisation covariance equals the spread of actual
    least-squares refits (numpy lstsq) of logs quantised with random grid phases."""
    rng = np.random.default_rng(8)
    n, q, sn = 2000, 1e-3, 2e-4
    t = np.arange(n) * 0.2
    X = np.stack([np.sin(t / 7.0), np.cos(t / 3.0)], axis=1) * 3e-3
    fitted = X @ np.array([1.0, 0.5]) + 0.4
    seg, w = np.zeros(n, np.int64), np.ones(n)
    C = cal.quantisation_covariance(-X, fitted, w, seg, q, sn, draws=400, seed=1)
    Xc = X - X.mean(0)
    fits = []
    for _ in range(400):
        ph = rng.uniform(0, q)
        yq = np.round((fitted + ph + sn * rng.standard_normal(n)) / q) * q - ph
        fits.append(np.linalg.lstsq(Xc, yq - yq.mean(), rcond=None)[0])
    ref = np.cov(np.asarray(fits).T)
    np.testing.assert_allclose(np.sqrt(np.diag(C)), np.sqrt(np.diag(ref)), rtol=0.12)
