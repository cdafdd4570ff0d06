"""The lane engine (walker.lanes) against the single-point kernel: the same numbers, bit for bit."""

from __future__ import annotations

import numba
import numpy as np
import pytest
from conftest import GAMMA, window_sample
from test_stride import CONTACT_AWAY_POINT, GRAZE_POINT, TINY_GRAZE_POINT

import walker
from walker import IntegratorSettings
from walker.integrate import WS_COLS, new_workspace, taylor_coefficients
from walker.simd import _LV, _LW, _LX, _LY, _NROWS, LANES, lane_taylor

PAPER_MP = (0.0, 0.0, 0.0, 0.0)  # the kernel parameters of the paper's model

# Where numba uses SVML, LLVM may vectorize the lanes' sin/cos with SVML's functions (last bit).
EXACT = not numba.config.USING_SVML


def _same(a, b):
    """Arrays equal bit for bit (NaN where NaN)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape
    if EXACT:
        np.testing.assert_array_equal(a.view(np.uint8), b.view(np.uint8))
    else:
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("order", [2, 3, 8, 20, 40])
def test_lane_taylor_is_taylor_coefficients_bit_for_bit(order):
    """For random states (wider than any orbit's) in every lane, lane_taylor's coefficients of
    theta1 - gamma and theta2 equal taylor_coefficients' for each lane alone, bit for bit."""
    rng = np.random.default_rng(order)
    lw = np.zeros((9, WS_COLS, LANES))
    ls = np.zeros((_NROWS, LANES))
    ws = new_workspace()
    for _ in range(20):
        ls[_LX] = rng.uniform(-2.0, 2.0, LANES)
        ls[_LV] = rng.uniform(-3.0, 3.0, LANES)
        ls[_LY] = rng.uniform(-3.0, 3.0, LANES)
        ls[_LW] = rng.uniform(-3.0, 3.0, LANES)
        lane_taylor(lw, ls, order, PAPER_MP)
        for lane in range(LANES):
            taylor_coefficients(
                ls[_LX, lane], ls[_LV, lane], ls[_LY, lane], ls[_LW, lane], order, PAPER_MP, ws
            )
            _same(lw[0, : order + 2, lane], ws[0, : order + 2])
            _same(lw[1, : order + 2, lane], ws[1, : order + 2])


def _special_points():
    """Points that exercise every branch: invalid, backward at t = 0, contact moving away, grazes,
    slow passages next to W^cs (timeouts with t_max = 8), a forward fall."""
    th = [-0.1, 0.0, 0.3, 0.3, CONTACT_AWAY_POINT[0], GRAZE_POINT[0], TINY_GRAZE_POINT[0], 0.2, 0.2]
    dth = [-0.2, -0.2, -0.05, 0.1, CONTACT_AWAY_POINT[1], GRAZE_POINT[1], TINY_GRAZE_POINT[1], -0.8, -0.2]
    for d in (1e-5, 1e-7, 1e-9):
        th.append(0.3)
        dth.append(float(walker.wcs(0.3, GAMMA)) - d)
    return np.array(th), np.array(dth)


def _compare(th, dth, gamma, n_max, **kw):
    want = walker.count_steps_serial(th, dth, gamma, n_max, kernel="scalar", **kw)
    for got in (
        walker.count_steps_serial(th, dth, gamma, n_max, **kw),
        walker.count_steps(th, dth, gamma, n_max, **kw),
    ):
        for x, y in zip(got, want, strict=True):
            _same(x, y)
    return want


@pytest.mark.parametrize("gamma", [0.011, 0.016, 0.019])
def test_count_steps_lanes_equal_scalar_on_the_window(gamma):
    """On 3 000 window points plus the special points, count_steps (lanes, serial and parallel)
    returns the single-point kernel's steps, end states and fall codes bit for bit (n_max = 60)."""
    th, dth = window_sample(3000, 21)
    sth, sdth = _special_points()
    th, dth = np.concatenate([th, sth]), np.concatenate([dth, sdth])
    steps, _, _, fall = _compare(th, dth, gamma, 60)
    assert len(np.unique(fall)) >= 3 and np.any(steps == 60) and np.any((steps > 0) & (steps < 60))


@pytest.mark.parametrize(
    "settings",
    [
        IntegratorSettings(order=6, tol=1e-10),
        IntegratorSettings(order=12, tol=1e-12, h_max=0.3, dt_scan=0.2),
        IntegratorSettings(order=30, tol=1e-18),
        IntegratorSettings(t_max=8.0),
        IntegratorSettings(order=8, tol=1e300, h_max=0.25),
    ],
)
def test_count_steps_lanes_equal_scalar_for_other_settings(settings):
    """Other orders, tolerances, step limits, scan lengths and time limits (timeouts): still bit
    for bit the single-point kernel's result, on 600 window points plus the special points."""
    th, dth = window_sample(600, 22)
    sth, sdth = _special_points()
    _compare(np.concatenate([th, sth]), np.concatenate([dth, sdth]), GAMMA, 20, settings=settings)


@pytest.mark.parametrize("n", [1, 3, LANES, LANES + 1, 3 * LANES - 1])
def test_fewer_points_than_lanes_and_ragged_ends(n):
    """Inputs smaller than the lane count, or not a multiple of it: lanes without points idle
    harmlessly and the results are the scalar kernel's."""
    th, dth = window_sample(n, 23)
    _compare(th, dth, GAMMA, 30)


def test_capture_with_lanes_equals_scalar():
    """Early capture (the round ball and the measured ellipses of the stable orbit at 0.011, and
    balls around the samples of the chaotic attractor at 0.019) gives the scalar kernel's result."""
    th, dth = window_sample(2000, 24)
    orb = walker.periodic_orbit(GAMMA)
    regions = walker.orbit_regions(GAMMA, orb.points, orb.period)
    for cap in (
        (orb.points, walker.capture_radius(orb.jacobian)),
        walker.capture_index(orb.points, 0.0, True, 100, regions=regions),
    ):
        steps = _compare(th, dth, GAMMA, 100, capture=cap)[0]
        assert np.any(steps == 100)
    att = walker.attractor(0.019, 500, 2000, seed=0)
    _compare(th, dth, 0.019, 100, capture=(att.points, 1e-6, False))


def test_parallel_lanes_deterministic_over_threads():
    """Parallel lanes on 1 and 2 threads give the same arrays as the serial lanes."""
    th, dth = window_sample(5000, 25)
    want = walker.count_steps_serial(th, dth, GAMMA, 40)
    nthreads = numba.get_num_threads()
    try:
        for k in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(k)
            for x, y in zip(walker.count_steps(th, dth, GAMMA, 40), want, strict=True):
                np.testing.assert_array_equal(x, y)
    finally:
        numba.set_num_threads(nthreads)


def test_kernel_argument_is_checked():
    """An unknown kernel name is a ValueError."""
    with pytest.raises(ValueError, match="kernel"):
        walker.count_steps(0.2, -0.2, GAMMA, 3, kernel="gpu")
