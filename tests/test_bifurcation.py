"""Cascade, crisis and transient chaos: the generic tools on the logistic map, then the walker."""

import numpy as np
import orbit_reference as ref
import pytest

from walker.attractor import attractor
from walker.bifurcation import (
    attractor_survives,
    bisect_crisis,
    escape_paths,
    escape_times,
    fit_lifetime_exponent,
    follow_attractor,
    locate_crisis,
    logistic_step,
    survives_all,
    transient_lifetimes,
    walker_step,
)
from walker.doubling import period_doubling, period_doubling_cascade
from walker.orbits import periodic_orbit


def logistic_survives(r, n_starts=200, n_steps=2000):
    starts = np.random.default_rng(0).random(n_starts)
    return survives_all(logistic_step(r), starts, n_steps)


def test_logistic_crisis_bracketed_at_4():
    lo, hi = bisect_crisis(logistic_survives, 3.9, 4.1, 1e-6)
    assert hi - lo <= 1e-6
    # Above 4 the mean escape time is ~ pi / sqrt(r - 4): 4e5 orbit steps resolve r - 4 ~ 1e-10.
    assert lo <= 4.0 + 1e-9 and hi > 4.0


def test_bisect_crisis_validates_ends():
    with pytest.raises(ValueError, match="lower end"):
        bisect_crisis(lambda x: x < 1.0, 2.0, 3.0, 0.1)
    with pytest.raises(ValueError, match="upper end"):
        bisect_crisis(lambda x: x < 5.0, 2.0, 3.0, 0.1)
    lo, hi = bisect_crisis(lambda x: x < np.pi, 0.0, 10.0, 1e-9)
    assert lo < np.pi <= hi and hi - lo <= 1e-9


def test_escape_times_counts_steps():
    # x -> 2x escapes [0, 1] after floor(log2(1/x)) steps.
    def double(x):
        y = 2.0 * x
        return y, (y > 1.0)[:, 0]

    t = escape_times(double, np.array([0.6, 0.3, 0.1, 1e-9]), 20)
    assert list(t) == [0, 1, 3, 20]


def test_lifetime_exponent_recovered_on_logistic():
    rng = np.random.default_rng(1)
    eps = np.logspace(-6, -3, 4)
    tau = [escape_times(logistic_step(4.0 + e), rng.random(2000), 10**6).mean() for e in eps]
    fit = fit_lifetime_exponent(4.0 + eps, tau, 4.0)
    assert abs(fit.alpha - 0.5) < 0.05
    assert fit.alpha_err < 0.05
    # Prefactor: escape per step ~ density 2/pi at x = 1/2 times the width sqrt(r - 4)/2.
    assert abs(np.exp(fit.log_prefactor) - np.pi) < 0.5


def test_fit_exact_power_law():
    g = np.linspace(0.1, 1.0, 7)
    fit = fit_lifetime_exponent(g + 2.0, 3.0 * g**-1.25, 2.0)
    assert abs(fit.alpha - 1.25) < 1e-12 and fit.alpha_err < 1e-10
    assert abs(fit.log_prefactor - np.log(3.0)) < 1e-12
    with pytest.raises(ValueError):
        fit_lifetime_exponent([1.0, 2.0], [1.0, 1.0], 1.5)


def test_first_flip_agrees_with_multipliers_either_side():
    pd = period_doubling(0.0145, 0.0155, 1)
    below = periodic_orbit(pd.gamma - 1e-5, 1, pd.orbit.points[0])
    above = periodic_orbit(pd.gamma + 1e-5, 1, pd.orbit.points[0])
    assert below.stable and np.min(below.multipliers.real) > -1.0
    assert not above.stable and np.min(above.multipliers.real) < -1.0
    assert np.all(np.abs(below.multipliers.imag) < 1e-12)


def test_cascade_ordering():
    """The first three flips (periods 1 -> 2 -> 4 -> 8) and the first Feigenbaum ratio against an
    independent location of the flips (another algorithm on walker's map: orbit_reference.cascade_flips:
    its own Newton on S^p and Richardson Jacobian, Brent on the eigenvalue criterion min Re(mu) = -1).
    The first ratio of a cascade is not universal (4.669 is the limit), so it is checked against that
    computation: measured 5.2592253 both ways, flips within 3e-12; asserted to 1e-10 in gamma and 1e-6
    relative in the ratio (a flip error e moves the ratio by about e / (g3 - g2) ~ 2e3 e)."""
    c = period_doubling_cascade(3)
    g1, g2, g3 = c.gammas
    assert 0.0150 < g1 < 0.0152 and g1 < g2 < g3 < 0.019
    assert [b.period for b in c.bifurcations] == [1, 2, 4]
    # The paper's figures: period 2 at 0.016, period 4 at 0.0178.
    assert g1 < 0.016 < g2 < 0.0178 < g3
    flips = ref.cascade_flips(ref.walker_map, c)
    np.testing.assert_allclose(c.gammas, flips, rtol=0, atol=1e-10)
    ratio = (flips[1] - flips[0]) / (flips[2] - flips[1])
    assert abs(c.ratios[0] - ratio) < 1e-6 * ratio, (c.ratios[0], ratio)


@pytest.mark.slow
def test_cascade_against_the_scipy_map():
    """As test_cascade_ordering, with the flips located on the independent scipy map (DOP853,
    rtol = atol = 1e-13, tests/reference.py): the integrator is independent too. Measured: flips
    within 3e-12, first ratio 5.2592253 (difference 2e-8)."""
    c = period_doubling_cascade(3)
    flips = ref.cascade_flips(ref.scipy_map, c)
    np.testing.assert_allclose(c.gammas, flips, rtol=0, atol=1e-10)
    ratio = (flips[1] - flips[0]) / (flips[2] - flips[1])
    assert abs(c.ratios[0] - ratio) < 1e-6 * ratio, (c.ratios[0], ratio)


def test_follow_attractor_sweep():
    """Periods 1, 2, 4 and chaos at the paper's slopes. At the periodic ones the multipliers and the
    exponent are checked against the orbit found by orbit_reference's own Newton and Jacobian of
    S^p: multipliers to 1e-6 (walker's default finite-difference step leaves 2.7e-7 at period 4:
    test_orbits.py::test_period_four_multipliers_to_the_documented_accuracy), exponent equal to
    log(max |mu|) / p to 0.01 (450 averaged steps, not a whole number of periods: the one-step logs
    vary by ~1.6 over a period, so ~4e-3 is expected). At 0.019 the exponent is 0.394 (independent
    two-trajectory estimate, test_attractor) within 0.05 = 4 standard deviations of a 450-step
    finite-time exponent."""
    gammas = [0.011, 0.016, 0.0178, 0.019]
    sw = follow_attractor(gammas, 2000, 500, seed=0)
    assert list(sw.period) == [1, 2, 4, 0]
    assert not sw.fell.any()
    assert np.isnan(sw.multipliers[3]).all() and np.all(np.abs(sw.multipliers[:3]) < 1.0)
    for i, p in enumerate(sw.period[:3]):
        _, jac = ref.fixed_point(ref.walker_map, sw.points[i, -1], gammas[i], int(p))
        mu = np.linalg.eigvals(jac)
        np.testing.assert_allclose(np.sort_complex(sw.multipliers[i]), np.sort_complex(mu), atol=1e-6)
        assert abs(sw.lyapunov[i] - np.log(np.max(np.abs(mu))) / p) < 0.01
    assert abs(sw.lyapunov[3] - 0.394) < 0.05
    assert sw.points.shape == (4, 500, 2)


def test_walker_step_matches_compiled_counts():
    ref = attractor(0.019, 500, 50, seed=0)
    starts = ref.points[:10]
    a = escape_times(walker_step(0.0195), starts, 200)
    b = transient_lifetimes(0.0195, starts, 200)
    assert np.array_equal(a, b)


def test_walker_crisis_criterion_ends():
    ref = attractor(0.019, 1000, 500, seed=0)
    assert attractor_survives(0.0190, ref.points, 2000, 5)
    assert not attractor_survives(0.0192, ref.points, 2000, 5)


@pytest.mark.slow
def test_walker_crisis_bracket():
    c = locate_crisis(0.0190, 0.0190, 0.0191, tol=1e-6, n_steps=5000, n_seeds=10)
    assert c.hi - c.lo <= 1e-6
    assert 0.01903 < c.lo < c.hi < 0.0191


def test_lifetimes_chain_past_int16_cap():
    orb = periodic_orbit(0.011)
    life = transient_lifetimes(0.011, orb.points, 40000)
    assert life.dtype == np.int64 and life[0] == 40000


def test_escape_paths_above_crisis():
    ref = attractor(0.019, 1000, 500, seed=0)
    ep = escape_paths(0.0195, ref.points[:5], 5000)
    assert np.all(ep.causes > 0) and np.array_equal(
        ep.lifetimes, transient_lifetimes(0.0195, ref.points[:5], 5000)
    )
    assert np.all(np.isfinite(ep.last_points[:, -1]))
