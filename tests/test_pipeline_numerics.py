"""The few numerical helpers of the pipeline, against walker and exact answers."""

from __future__ import annotations

import numpy as np

import walker
from pipeline.config import grids
from pipeline.config.grids import axes as grid_axes
from walker import jump_points
from walker.separatrix import BRANCHES, bisect_separatrix, saddle_branches

GAMMA = 0.011


def test_bisection_finds_the_exact_separatrix():
    th = np.linspace(0.05, 1.0, 12)
    got = bisect_separatrix(th, GAMMA, tol=1e-13)
    np.testing.assert_allclose(got, walker.wcs(th, GAMMA), rtol=0, atol=1e-12)


def test_saddle_branches_lie_on_the_saddle_energy_level():
    th, dth = saddle_branches(GAMMA, 50, 1.0)
    assert th.shape == dth.shape == (len(BRANCHES), 50)
    energy = 0.5 * dth**2 + np.cos(th - GAMMA)
    np.testing.assert_allclose(energy, 1.0, atol=1e-14)
    # ws+: theta1 > gamma moving back towards it; wu+: theta1 > gamma moving away
    assert np.all(th[0, 1:] > GAMMA) and np.all(dth[0, 1:] < 0)
    assert np.all(th[2, 1:] > GAMMA) and np.all(dth[2, 1:] > 0)
    assert np.all(th[1, 1:] < GAMMA) and np.all(dth[1, 1:] > 0)
    assert np.all(th[3, 1:] < GAMMA) and np.all(dth[3, 1:] < 0)
    np.testing.assert_array_equal(th[:, 0], GAMMA)


def test_jump_points_equal_walker_jump():
    rng = np.random.default_rng(1)
    a, b = rng.uniform(-0.45, -0.1, 20), rng.uniform(-0.5, -0.1, 20)
    got = jump_points(a, b)
    for i in range(20):
        ref = walker.jump(a[i], b[i])
        assert got[0][i] == ref[0] and got[1][i] == ref[1]


def test_grid_points_are_cell_centres_in_the_frame():
    g = grids.load_grid("smoke")
    x, y = grid_axes(g)
    ax = {"x": x, "y": y}
    assert ax["x"].size == 32 and np.isclose(ax["x"][0], -0.04 + 0.03 / 32)
    th, dth = grids.points(g)
    u, v = walker.to_rotated(th, dth)
    np.testing.assert_allclose(u, np.broadcast_to(ax["x"], u.shape), atol=1e-15)
    np.testing.assert_allclose(v, np.broadcast_to(ax["y"][:, None], v.shape), atol=1e-15)
    window = {"y": slice(16, 32), "x": slice(0, 16)}
    tw, dw = grids.points(g, window)
    np.testing.assert_array_equal(tw, th[16:, :16])
    np.testing.assert_array_equal(dw, dth[16:, :16])


def test_section_grid_points():
    g = grids.load_grid("section")
    th, dth = grids.points(dict(g, shape=[4, 8], chunk=[4, 8]))
    assert th.shape == (4, 8) and np.all(th > 0) and np.all(dth < 0)
    np.testing.assert_allclose(th[0, 0], 0.1 + 0.9 / 16)
