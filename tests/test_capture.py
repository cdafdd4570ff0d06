"""walker.capture: the ball lookup against brute force, and early capture against the plain rule
(a stable periodic orbit at gamma 0.011, the chaotic attractor at 0.019)."""

from __future__ import annotations

import numpy as np
import pytest

import walker
from walker.capture import NO_CAPTURE, captured


def _query(index, th, dth, steps, n_max):
    return captured(th, dth, steps, n_max, index)


def test_lookup_matches_brute_force_near_and_far():
    rng = np.random.default_rng(3)
    # samples on a curve, queries scattered around them at distances on both sides of r
    t = rng.random(3000)
    pts = np.column_stack([0.25 + 0.02 * t, -0.24 + 0.01 * np.sin(9 * t)])
    r, n_max = 2e-5, 40
    index = walker.capture_index(pts, r, False, n_max)
    look = pts[: pts.shape[0] - n_max + 1]
    q = look[rng.integers(0, look.shape[0], 4000)] + rng.normal(0, 2e-5, (4000, 2))
    q = np.vstack([q, rng.uniform([0.2, -0.3], [0.3, -0.2], (500, 2))])
    hits = 0
    for th, dth in q:
        d = np.hypot(look[:, 0] - th, look[:, 1] - dth)
        k = _query(index, th, dth, 7, n_max)
        assert (k >= 0) == bool((d < r).any())
        if k >= 0:
            hits += 1
            j = k - (n_max - 7)  # the sample met, advanced by the steps left
            assert d[j] < r
    assert 1000 < hits < 4000  # both outcomes exercised


def test_periodic_phase_and_edge_cases():
    orbit = np.array([[0.2, -0.2], [0.21, -0.19], [0.22, -0.18]])
    index = walker.capture_index(orbit, 1e-6, True)
    # met point 1 after 5 of 200 steps: the end state is the orbit point 195 steps further on
    assert _query(index, 0.21 + 5e-7, -0.19, 5, 200) == (1 + 195) % 3
    assert _query(index, 0.21 + 2e-6, -0.19, 5, 200) == -1
    assert _query(index, 5.0, 5.0, 5, 200) == -1 and _query(index, np.nan, 0.0, 5, 200) == -1
    assert walker.capture_index(orbit, 0.0) is NO_CAPTURE
    assert walker.capture_index(orbit[:10], 1e-6, False, 200) is NO_CAPTURE  # fewer samples than steps
    for bad in (-1.0, np.inf):
        with pytest.raises(ValueError):
            walker.capture_index(orbit, bad)
    with pytest.raises(ValueError):
        walker.capture_index([[0.2, np.nan]], 1e-6)


def _box(lo, hi, n):
    th, dth = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n), indexing="ij")
    return th.ravel(), dth.ravel()


def _agrees_with_plain(th, dth, gamma, capture, atol):
    """Labels of ``capture`` equal to the plain rule's, end states of B within ``atol`` (exact
    elsewhere); returns (plain, captured, B mask)."""
    plain = walker.count_steps(th, dth, gamma, 200)
    cap = walker.count_steps(th, dth, gamma, 200, capture=capture)
    b = plain[0] == 200
    assert 0.02 < b.mean() < 0.98
    np.testing.assert_array_equal(cap[0], plain[0])
    np.testing.assert_array_equal(cap[3], plain[3])
    np.testing.assert_array_equal(cap[1][~b], plain[1][~b])
    np.testing.assert_allclose(cap[1][b], plain[1][b], rtol=0, atol=atol)
    np.testing.assert_allclose(cap[2][b], plain[2][b], rtol=0, atol=atol)
    return plain, cap, b


def test_orbit_capture_agrees_with_the_plain_rule():
    a = walker.attractor(0.011, 300, 300, seed=0)
    assert a.period == 1 and a.orbit.stable
    r = walker.capture_radius(a.orbit.jacobian, 1e-6)
    z = a.orbit.points[0]
    _agrees_with_plain(*_box(z - 0.05, z + 0.05, 30), 0.011, (a.orbit.points, r), 1e-9)


@pytest.mark.parametrize("gamma, period", [(0.011, 1), (0.0178, 4)])
def test_orbit_regions_are_mapped_into_themselves(gamma, period):
    # an independent check of what orbit_regions measured on 32 directions: 256 points on each
    # region's boundary come back strictly inside after one period
    a = walker.attractor(gamma, 2000, 400, seed=0)
    assert a.period == period and a.orbit.stable
    reg = walker.orbit_regions(gamma, a.orbit.points, period)
    assert np.all(reg.radii > 0) and np.all(reg.rates < 1) and 0 < reg.horizon < 200
    t = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    for z, W, s in zip(a.orbit.points, reg.bases, reg.radii, strict=True):
        V = np.linalg.inv(W)
        x = z + (s * np.column_stack([np.cos(t), np.sin(t)])) @ V.T
        end, _, fell = walker.iterate_map(x, gamma, period)
        assert not fell.any()
        u = (end - z) @ W.T
        assert np.max(np.linalg.norm(u, axis=1)) < s
    # far larger than the round ball of capture_radius
    assert np.min(reg.radii) > 100 * walker.capture_radius(a.orbit.jacobian, 1e-6)


@pytest.mark.parametrize("gamma", [0.011, 0.0178])
def test_region_capture_agrees_with_the_plain_rule(gamma):
    a = walker.attractor(gamma, 2000, 400, seed=0)
    reg = walker.orbit_regions(gamma, a.orbit.points, a.period)
    index = walker.capture_index(a.orbit.points, 0.0, True, 200, regions=reg)
    z = a.orbit.points[0]
    _, cap, b = _agrees_with_plain(*_box(z - 0.03, z + 0.03, 30), gamma, index, 1e-12)
    # and it did capture: those end states are orbit points exactly
    orbit = {tuple(p) for p in a.orbit.points}
    hits = sum((x, y) in orbit for x, y in zip(cap[1][b], cap[2][b], strict=True))
    assert hits > 0.5 * b.sum()


@pytest.fixture(scope="module")
def chaotic():
    a = walker.attractor(0.019, 2000, 20000, seed=0)
    assert a.period == 0 and not a.fell and a.lyapunov > 0.1
    return a


def test_sample_capture_agrees_with_the_plain_rule_at_a_chaotic_attractor(chaotic):
    pts = chaotic.points
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = hi - lo
    th, dth = _box(lo - 0.2 * span, hi + 0.2 * span, 36)
    plain = walker.count_steps(th, dth, 0.019, 200)
    index = walker.capture_index(pts, 1e-6, False, 200)
    cap = walker.count_steps(th, dth, 0.019, 200, capture=index)
    b = plain[0] == 200
    assert 0.05 < b.mean() < 0.95
    np.testing.assert_array_equal(cap[0], plain[0])
    np.testing.assert_array_equal(cap[3], plain[3])
    np.testing.assert_array_equal(cap[1][~b], plain[1][~b])
    # captured: the end state is a stored sample (one reached within the n_max - 1 steps left)
    end = np.column_stack([cap[1][b], cap[2][b]])
    stored = {tuple(p) for p in pts}
    n_stored = sum(tuple(e) in stored for e in end)
    assert n_stored > 0.9 * end.shape[0]  # nearly all are captured before step n_max
    # the tuple form builds the same index
    again = walker.count_steps(th, dth, 0.019, 200, capture=(pts, 1e-6, False))
    for x, y in zip(cap, again, strict=True):
        np.testing.assert_array_equal(x, y)


def test_a_sample_index_refuses_a_larger_step_cap(chaotic):
    index = walker.capture_index(chaotic.points, 1e-6, False, 200)
    with pytest.raises(ValueError, match="smaller n_max"):
        walker.count_steps(np.array([0.25]), np.array([-0.24]), 0.019, 300, capture=index)
    with pytest.raises(ValueError, match="periodic flag"):
        walker.count_steps(np.array([0.25]), np.array([-0.24]), 0.019, 50, capture=(chaotic.points, 1e-6, 0))
