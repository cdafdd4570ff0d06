"""Attractors of S along the cascade: periods 1, 2, 4 and chaos, with their Lyapunov exponents."""

import numpy as np
import pytest

from walker.attractor import attractor, detect_period, lyapunov_exponent, perturbed_starts
from walker.orbits import periodic_orbit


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
    a = attractor(0.019, 2000, 3000, seed=2)
    assert not a.fell and a.period == 0 and a.orbit is None
    assert a.lyapunov > 0.1
    assert a.points.shape == (3000, 2) and np.all(a.step_times > 3.0)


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
