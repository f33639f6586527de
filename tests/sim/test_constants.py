"""The plant's constants (actuator, turbine, grid) and the reference governor's settings are
traced inputs of the scan: checked against the plain loop, against central differences, and
for not recompiling."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from govjax import GovernorParams, GridParams, Mechanics, Numerics
from govjax.sim import engine as sm
from govjax.model.plant import PlantConstants
from govjax.sim.drivers import simulate_traced
from govjax.sim.engine import make_config
from govjax.sim.sensitivity import CONSTANTS, MECH_WRT

from helpers import random_frequency, simulate, study, trace
from reference import simulate_reference

LINEAR = Numerics(input_interp="linear")


def gradients(df, params=GovernorParams(), *, mech=None, **kw):
    """``Study.gradients`` of the array ``df`` read linearly (``helpers.study``)."""
    return study(df, mech=mech).gradients(params, **kw)

MECH = Mechanics(ty=0.4, by=0.0006, td=0.234)
GRID = GridParams(k=0.6, tw=2.0, m=8.0, d=0.8, tp=0.2)
IN_SERVICE = GovernorParams(kp=2.0, ki=0.6, bp=0.05, tf=0.5, floating_dead_zone=0.0001)
STUDY = GovernorParams(kp=3.0, ki=0.8)
"""Settings under study other than the reference's (Table 1): with the reference's own
settings the closed loop gives back the measured frequency whatever the grid, so its
sensitivity to M and D would be only the tp pole's."""


@pytest.fixture(scope="module")
def hour():
    return random_frequency(3600, seed=4)


def _reference(df, p=GovernorParams(), mech=Mechanics(), grid=GridParams(), reference=None,
               **kw):
    return simulate_reference(df, **p._asdict(), ty=mech.ty, by=mech.by, td=mech.td, K=grid.k,
                              Tw=grid.tw, M=grid.m, D=grid.d, tp=grid.tp, reference=reference,
                              **kw)


@pytest.mark.parametrize("p", [GovernorParams(), GovernorParams(kp=3.0, ki=0.8, dead_zone=1e-4)])
def test_non_default_plant_and_reference_match_the_plain_loop(hour, p):
    ref = _reference(hour[:1201], p, MECH, GRID, IN_SERVICE._asdict())
    got = simulate(hour[:1201], p, mech=MECH, grid=GRID, reference=IN_SERVICE)
    for k in ("distance_pu", "freq_mean_offset_hz", "freq_std_hz"):
        assert getattr(got, k) == pytest.approx(ref[k], rel=1e-9), k
    assert got.movements == ref["movements"]


def test_the_settings_in_service_give_back_the_measured_frequency(hour):
    """The reference governor is the one the frequency was measured with: the closed loop with
    those settings reproduces the measurement (up to the grid inverse's tp pole); with Table 1's
    reference it does not."""
    r = simulate(hour, IN_SERVICE, mech=MECH, grid=GRID, reference=IN_SERVICE)
    assert r.freq_std_hz == pytest.approx(r.measured_std_hz, rel=3e-3)
    other = simulate(hour, IN_SERVICE, mech=MECH, grid=GRID)
    assert abs(other.freq_std_hz / other.measured_std_hz - 1) > 10 * abs(
        r.freq_std_hz / r.measured_std_hz - 1)


def test_new_constants_do_not_recompile(hour):
    df = hour[:301]
    nu = Numerics(max_delay=1.0)   # a buffer for every delay up to 1 s: one compiled scan
    simulate(df, numerics=nu)
    before = sm.run_chunk_jit._cache_size()
    for mech, grid, refp in ((MECH, GRID, IN_SERVICE), (Mechanics(td=0.0), GridParams(m=5.0),
                                                         GovernorParams(kp=4.0))):
        simulate(df, mech=mech, grid=grid, reference=refp, numerics=nu)
    assert sm.run_chunk_jit._cache_size() == before
    cfg = make_config(1.0, LINEAR, "smooth")
    compiles = []
    f = jax.jit(lambda m, g: (compiles.append(1), simulate_traced(
        GovernorParams(), df, cfg, 1e-6, plant=PlantConstants(actuator=m, grid=g)
    ).freq_std_hz)[1])
    a = f(Mechanics(), GridParams())
    b = f(MECH, GRID)
    assert len(compiles) == 1 and float(a) != float(b)


def test_a_delay_beyond_the_buffer_is_refused_and_a_longer_buffer_takes_it(hour):
    with pytest.raises(ValueError, match="longer than the delay buffer.*max_delay"):
        simulate(hour[:100], mech=Mechanics(td=1.5))
    r = simulate(hour[:301], mech=Mechanics(td=1.5), numerics=Numerics(max_delay=2.0))
    ref = _reference(hour[:301], mech=Mechanics(td=1.5))
    assert r.distance_pu == pytest.approx(ref["distance_pu"], rel=1e-9)


@pytest.fixture(scope="module")
def twenty_min(hour):
    """The first 20 minutes of ``hour``: enough for the derivatives' checks (relative ones)."""
    return hour[:1201]


def _fd(hour, name, base_mech, base_grid, temperature, mode, study=None):
    study = STUDY if study is None else study
    cfg = make_config(1.0, LINEAR, mode)
    f = jax.jit(lambda m, g: simulate_traced(study, hour, cfg, temperature,
                                             plant=PlantConstants(actuator=m, grid=g)))

    def at(x):
        if name in MECH_WRT:
            return f(base_mech._replace(**{name: x}), base_grid)
        return f(base_mech, base_grid._replace(**{name: x}))

    x = getattr(base_mech, name) if name in MECH_WRT else getattr(base_grid, name)
    h = 1e-6 * x
    rp, rm = at(x + h), at(x - h)
    return {o: (float(getattr(rp, o)) - float(getattr(rm, o))) / (2 * h)
            for o in ("distance_pu", "freq_std_hz")}


def test_gradients_wrt_the_constants_match_central_differences(twenty_min):
    """Smooth mode, T = 1e-6, 20 minutes, relative step 1e-6, 1e-4 relative (as for the settings),
    at Table 1-2's constants. The grid's constants do not reach the open-loop GVO: d distance /
    d (tw, k, m, d) is 0. (At a wider backlash, 0.0006 pu with Ty 0.4 s, the smooth play's C1
    corners make the central differences of freq_std in Ty depend on the step: 1.5 % apart at
    steps of 4e-7 and 4e-6 s, the latter within 1.4e-4 of the derivative.)"""
    T = 1e-6
    hour = twenty_min
    g = gradients(hour, STUDY, temperature=T, wrt=CONSTANTS, outputs=("distance_pu",
                                                                       "freq_std_hz"))
    assert set(g["units"]["freq_std_hz"]) == set(CONSTANTS)
    for k in CONSTANTS:
        fd = _fd(hour, k, Mechanics(), GridParams(), T, "smooth")
        for o in ("distance_pu", "freq_std_hz"):
            if o == "distance_pu" and k not in MECH_WRT:
                assert g["grad"][o][k] == 0.0 and fd[o] == 0.0, k
                continue
            assert g["grad"][o][k] == pytest.approx(fd[o], rel=1e-4), (o, k)


def test_exact_mode_gradients_wrt_the_lag_and_the_inertia(twenty_min):
    """ty and m act smoothly even in exact mode: the exact model's derivative (no backlash
    here, which switches at instants that move with them); 20 minutes."""
    hour = twenty_min
    mech = Mechanics(by=0.0)
    g = gradients(hour, STUDY, mode="exact", wrt=("ty", "m"), mech=mech,
                  outputs=("distance_pu", "freq_std_hz"))
    for k in ("ty", "m"):
        fd = _fd(hour, k, mech, GridParams(), 0.0, "exact")
        for o in ("distance_pu", "freq_std_hz"):
            if o == "distance_pu" and k == "m":
                assert g["grad"][o][k] == 0.0
                continue
            assert g["grad"][o][k] == pytest.approx(fd[o], rel=1e-4), (o, k)


def test_exact_mode_refuses_what_it_cannot_differentiate(hour):
    with pytest.raises(ValueError, match="smooth"):
        gradients(hour[:100], mode="exact", wrt=("by",))
    with pytest.raises(ValueError, match="movement count"):
        gradients(hour[:100], mode="exact", wrt=("ty",), outputs=("movements",))


def test_the_delay_is_differentiable_in_its_value():
    """d y / d Td of the interpolated delay is the slope between its two taps."""
    from govjax.model import governor as gv

    cfg = gv.StepConfig.make(0.01)
    buf = jnp.arange(cfg.buffer_len, dtype=jnp.float64) ** 2   # z[k-L] .. z[k-1]
    z_now = jnp.float64(cfg.buffer_len ** 2)

    def y(td):
        return gv.delay_output(buf, z_now, gv.mech_coefficients(Mechanics(td=td), cfg))[0]

    for td, n in ((0.097, 9), (0.004, 0), (0.5, 50), (0.1, 10)):  # whole steps: slope from above
        ext = np.append(np.asarray(buf), float(z_now))
        L = cfg.buffer_len
        z_n, z_old = ext[L - n], ext[L - n - 1]
        frac = max(td / 0.01 - n, 0.0) if abs(td / 0.01 - n) > 1e-9 else 0.0
        assert float(y(td)) == pytest.approx((1 - frac) * z_n + frac * z_old, rel=1e-12)
        assert float(jax.grad(y)(td)) == pytest.approx((z_old - z_n) / 0.01, rel=1e-9)


def test_the_reference_governor_is_the_in_service_settings(hour):
    """The trace's reference GVO is the in-service settings' own open-loop GVO (every driver
    taking the plant alike is tests/sim/test_contract.py's table)."""
    df = hour[:601]
    kw = dict(mech=MECH, grid=GRID, reference=IN_SERVICE)
    tr = trace(df, STUDY, duration_s=599, **kw)
    own = trace(df, IN_SERVICE, duration_s=599, **kw)
    np.testing.assert_allclose(tr["y_ref"], own["y_open"], rtol=0, atol=1e-15)


def b_val(r, k, i):
    return float(np.asarray(getattr(r, k))[i])


def test_the_buffer_fits_the_delay_and_gives_what_a_long_one_gives(hour):
    """Without a stated largest delay the buffer is the actuator's delay rounded up to a power
    of two of steps (Table 1's 0.097 s at dt 0.01 s needs 10 entries: 16), and gives the same
    figures as the 1 s buffer."""
    assert make_config(1.0, LINEAR, mech=Mechanics()).step.buffer_len == 16
    assert make_config(1.0, LINEAR, mech=MECH).step.buffer_len == 32    # 0.234 s: 24 entries
    short = simulate(hour[:301], mech=MECH, grid=GRID)
    long_ = simulate(hour[:301], mech=MECH, grid=GRID, numerics=Numerics(max_delay=1.0))
    for k in ("distance_pu", "movements", "freq_std_hz"):
        assert getattr(short, k) == pytest.approx(getattr(long_, k), rel=1e-12, abs=1e-15)
