"""Attractors of S along the cascade: periods 1, 2, 4 and chaos, with their Lyapunov exponents."""

import numpy as np
import pytest
from orbit_reference import benettin_lyapunov

import walker
from walker.attractor import attractor, detect_period, lyapunov_exponent, perturbed_starts
from walker.orbits import periodic_orbit


def lyapunov_reference(gamma, n_orbits, n_steps, seed=7, n_transient=1000):
    """Independent estimate of the largest Lyapunov exponent at ``gamma``: ``n_orbits`` orbits from
    independent random starts (1e-6 around the period-1 gait, ``n_transient`` steps dropped), each by
    the two-trajectory (Benettin) method of ``orbit_reference`` -- no Jacobian, no tangent vector,
    none of walker.attractor's code. Returns ``(mean, sd)``: the mean over the orbits and the spread
    of one orbit's finite-time exponent over ``n_steps - 100`` steps."""
    rng = np.random.default_rng(seed)
    z = periodic_orbit(gamma, 1).points[0] + 1e-6 * rng.standard_normal((n_orbits, 2))
    for _ in range(n_transient):
        a, b, _, _ = walker.stride(z[:, 0], z[:, 1], gamma)
        z = np.stack([a, b], axis=1)
    lam = benettin_lyapunov(z, gamma, n_steps)
    return float(lam.mean()), float(lam.std(ddof=1))


def test_period_one_at_0_011_and_lyapunov_matches_multiplier():
    a = attractor(0.011, 1000, 2000, seed=0)
    assert not a.fell and a.period == 1
    assert a.orbit is not None and a.orbit.stable
    expected = np.log(np.max(np.abs(a.orbit.multipliers)))
    assert a.lyapunov < 0.0
    assert abs(a.lyapunov - expected) < 0.01
    assert np.max(np.abs(a.points[-1] - a.orbit.points[0])) < 1e-9


@pytest.mark.parametrize(("gamma", "period"), [(0.016, 2), (0.0178, 4)])
def test_attracting_period_2_and_4(gamma, period):
    a = attractor(gamma, 3000, 1000, seed=1)
    assert not a.fell and a.period == period
    assert a.orbit.stable and a.orbit.residual < 1e-11
    assert a.lyapunov < 0.0
    # The samples cycle through the Newton-refined orbit's points.
    d = np.min(np.abs(a.points[-1][None, :] - a.orbit.points).max(axis=1))
    assert d < 1e-8


def test_chaotic_at_0_019():
    """At gamma = 0.019 the attractor is chaotic, and its Lyapunov exponent (walker's tangent-map
    method, 3000 samples) is checked two ways against the two-trajectory (Benettin) method of
    orbit_reference, which uses no Jacobian: (1) along the same orbit the two algorithms agree to
    1e-4 (measured 4e-7: only the start of the averaging differs); (2) the exponent is within
    4 standard deviations of the mean over 32 independent orbits (0.394; 256 orbits x 2900 steps give
    0.3939 +- 0.0003, the slow test), the deviation being that of one orbit's finite-time exponent
    over the 2700 averaged steps (about 0.005) combined with the reference's own standard error."""
    a = attractor(0.019, 2000, 3000, seed=2)
    assert not a.fell and a.period == 0 and a.orbit is None
    assert a.points.shape == (3000, 2) and np.all(a.step_times > 3.0)
    same = benettin_lyapunov(a.points[:1], 0.019, 3000, skip=300)[0]  # walker drops the first tenth
    assert abs(a.lyapunov - same) < 1e-4
    n_ref, steps_ref = 32, 1500
    ref, sd = lyapunov_reference(0.019, n_ref, steps_ref)
    sd_code = sd * np.sqrt((steps_ref - 100) / 2700)  # the finite-time spread scales like 1/sqrt(steps)
    tol = 4.0 * np.hypot(sd_code, sd / np.sqrt(n_ref))
    assert 0.35 < ref < 0.45 and tol < 0.03, (ref, tol)
    assert abs(a.lyapunov - ref) < tol, (a.lyapunov, ref, tol)


@pytest.mark.slow
def test_lyapunov_at_0_019_against_a_long_independent_reference():
    """The exponent of a 30000-sample orbit (walker's tangent-map method) equals the mean of 256
    independent two-trajectory (Benettin) estimates of 2900 steps each within 4 standard deviations
    (one orbit's finite-time spread scaled to 27000 steps, and the reference's standard error: about
    0.006 in all; measured 0.3913 against 0.3939 +- 0.0003)."""
    a = attractor(0.019, 1000, 30000, seed=3)
    assert not a.fell and a.period == 0
    ref, sd = lyapunov_reference(0.019, 256, 3000, seed=11)
    tol = 4.0 * np.hypot(sd * np.sqrt(2900 / 27000), sd / 16)
    assert tol < 0.008, tol
    assert abs(a.lyapunov - ref) < tol, (a.lyapunov, ref, tol)


def test_start_and_seed_reproducible():
    a = attractor(0.019, 200, 300, seed=5)
    b = attractor(0.019, 200, 300, seed=5)
    assert np.array_equal(a.points, b.points)
    c = attractor(0.019, 200, 300, start=a.points[-1])
    assert np.isfinite(c.lyapunov) and c.points.shape == (300, 2)


def test_fall_is_reported():
    a = attractor(0.009, 10, 10, start=[0.6, -0.05])
    assert a.fell and a.period == 0 and a.orbit is None


def test_detect_period_synthetic():
    k = np.arange(400)
    pts = np.stack([np.cos(2 * np.pi * k / 3), np.sin(2 * np.pi * k / 3)], axis=1)
    assert detect_period(pts, 8) == 3
    assert detect_period(pts, 2) == 0
    rng = np.random.default_rng(0)
    assert detect_period(rng.random((400, 2)), 64) == 0


def test_lyapunov_of_fixed_point_is_log_of_multiplier():
    orb = periodic_orbit(0.009)
    pts = np.repeat(orb.points, 400, axis=0)
    lam = lyapunov_exponent(pts, 0.009)
    assert abs(lam - np.log(np.abs(orb.multipliers[0]))) < 0.01


def test_perturbed_starts():
    pts = np.arange(20.0).reshape(10, 2)
    z = perturbed_starts(pts, 4, 0.0)
    assert z.shape == (4, 2) and np.array_equal(z[0], pts[0]) and np.array_equal(z[-1], pts[-1])
