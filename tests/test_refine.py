"""Boundary refinement (pipeline.refine): exact where its safety rule promises, on synthetic labels and
on the smoke grid with the real kernel."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline import grids
from pipeline.refine import coarse_span, refine_tile, uniform_blocks

N_MAX = 50


def synthetic(label_fn):
    """``compute`` and ``start`` over integer indices for a label function ``(j, i) -> steps``."""

    def start(j, i):
        return np.asarray(j, dtype=float) * 1e-3 + 0.2, -np.asarray(i, dtype=float) * 1e-3

    def compute(j, i):
        j, i = np.asarray(j), np.asarray(i)
        s = np.asarray(label_fn(j, i), dtype=np.int16)
        th, dth = start(j, i)
        th_end = np.where(s == N_MAX, 0.25, np.where(s == 0, th, th + s))
        dth_end = np.where(s == N_MAX, -0.25, np.where(s == 0, dth, dth - s))
        fall = np.where(s == N_MAX, 0, 1 + (s % 3)).astype(np.int8)
        return s, th_end, dth_end, fall

    return compute, start


def run_tiles(compute, start, shape, chunk, refine, margin):
    out = {
        k: np.zeros(shape, dtype=d) for k, d in (("steps", np.int16), ("fall", np.int8), ("computed", bool))
    }
    out["th"], out["dth"] = np.zeros(shape), np.zeros(shape)
    for j0 in range(0, shape[0], chunk):
        for i0 in range(0, shape[1], chunk):
            r = refine_tile(compute, start, (j0, j0 + chunk), (i0, i0 + chunk), refine, margin, N_MAX)
            sl = (slice(j0, j0 + chunk), slice(i0, i0 + chunk))
            out["steps"][sl], out["fall"][sl], out["computed"][sl] = r.steps, r.fall, r.computed
            out["th"][sl], out["dth"][sl] = r.theta1_end, r.dtheta1_end
    return out


def full(compute, shape):
    J, I = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    return compute(J, I)


def thick_shapes(R):
    """Labels made of regions that are everywhere at least R sqrt(2) thick: stripes 1.5 R and 6 R
    wide at several angles, a disk (B), far apart from each other."""

    def fn(j, i):
        y, x = j + 0.0, i + 0.0
        lab = np.zeros(np.broadcast(j, i).shape, dtype=np.int16)
        for ang, off, val, half in ((0.3, 20.0, 3, 0.75), (0.5, 60.0, 2, 3.0)):
            d = np.abs(np.cos(ang) * y - np.sin(ang) * x - off)
            lab = np.where(d < half * R, val, lab)
        lab = np.where((y - 20) ** 2 + (x - 110) ** 2 < (4.0 * R) ** 2, N_MAX, lab)
        return lab

    return fn


def test_coarse_span_and_blocks():
    assert coarse_span(0, 16, 4, 1) == (-1, 5)
    assert coarse_span(16, 32, 4, 0) == (4, 8)
    lab = np.zeros((6, 6), dtype=int)
    lab[5, 5] = 1
    u = uniform_blocks(lab, 1)  # 4x4 blocks
    assert u.shape == (3, 3) and not u[2, 2] and u[0, 0] and u[1, 1]


@pytest.mark.parametrize("refine", [2, 4])
def test_thick_features_are_exact(refine):
    compute, start = synthetic(thick_shapes(refine))
    shape = (128, 128)
    s, th, dth, f = full(compute, shape)
    out = run_tiles(compute, start, shape, 32, refine, 1)
    np.testing.assert_array_equal(out["steps"], s)
    np.testing.assert_array_equal(out["fall"], f)
    assert out["computed"].mean() < 0.6  # most points filled
    c = out["computed"]
    np.testing.assert_array_equal(out["th"][c], th[c])  # computed points: the kernel's values
    zero = ~c & (s == 0)
    np.testing.assert_array_equal(out["th"][zero], th[zero])  # steps == 0: the start point, exact
    walk = ~c & (s == N_MAX)
    assert walk.any()
    np.testing.assert_array_equal(out["th"][walk], 0.25)  # B: the samples' common end state
    mid = ~c & (s > 0) & (s < N_MAX)
    assert mid.any() and np.all(np.isnan(out["th"][mid]))  # not provable: NaN, computed=False


def test_basin_without_a_common_end_state_is_filled_with_nan():
    """A chaotic attractor: every point of B ends somewhere else. Its interior is still filled (the
    label is as safe as any), with NaN end states and computed=False; computed points keep theirs."""
    R = 4
    base_compute, start = synthetic(thick_shapes(R))

    def compute(j, i):
        s, th_end, dth_end, fall = base_compute(j, i)
        scatter = 1e-3 * np.sin(np.asarray(j, dtype=float) * 12.9898 + np.asarray(i, dtype=float) * 78.233)
        return s, np.where(s == N_MAX, 0.25 + scatter, th_end), dth_end, fall

    shape = (128, 128)
    s, th, _, f = full(compute, shape)
    out = run_tiles(compute, start, shape, 32, R, 1)
    np.testing.assert_array_equal(out["steps"], s)
    np.testing.assert_array_equal(out["fall"], f)
    walk = ~out["computed"] & (s == N_MAX)
    assert walk.sum() > 50 and np.all(np.isnan(out["th"][walk]))
    c = out["computed"]
    np.testing.assert_array_equal(out["th"][c], th[c])


def test_thin_slit_between_sample_rows_is_missed_on_a_sample_row_it_is_exact():
    R = 4

    def slit(j, i):  # one point wide, on row 42 (between sample rows 40 and 44), i < 100
        return np.where((j == 42) & (i < 100), 7, 0)

    compute, start = synthetic(slit)
    shape = (64, 128)
    s = full(compute, shape)[0]
    out = run_tiles(compute, start, shape, 32, R, 1)
    # the documented unsafe case: a slit thinner than R between two sample rows is missed (here
    # everywhere: it never meets a sample)
    assert np.all(out["steps"][42, :80] == 0) and np.all(s[42, :80] == 7)
    # the same slit on a sample row (row 44) is seen by the samples and computed exactly

    def slit_on_row(j, i):
        return np.where((j == 44) & (i < 100), 7, 0)

    compute, start = synthetic(slit_on_row)
    s = full(compute, shape)[0]
    out = run_tiles(compute, start, shape, 32, R, 1)
    np.testing.assert_array_equal(out["steps"], s)


def test_slanted_thin_slit_is_caught_when_the_margin_spans_its_sample_gaps():
    R = 4

    def slanted(j, i):  # one point wide, rising one row every 16 columns: meets a sample row every 64
        return np.where(j == 3 + i // 16, 7, 0)

    compute, start = synthetic(slanted)
    shape = (64, 256)
    s = full(compute, shape)[0]
    small = run_tiles(compute, start, shape, 64, R, 1)
    assert np.any(small["steps"] != s)  # gaps of 64 points > the 2 (M + 1) R = 16 of margin 1
    big = run_tiles(compute, start, shape, 64, R, 8)  # 2 (M + 1) R = 72 > 64: caught everywhere
    np.testing.assert_array_equal(big["steps"], s)


def test_smoke_grid_large_margin_computes_everything_and_equals_full():
    import walker

    g = dict(grids.load_grid("smoke"), shape=[32, 32], chunk=[16, 16])

    def compute(j, i):
        return walker.count_steps_serial(*grids.points_at(g, j, i), 0.011, N_MAX)

    def start(j, i):
        return grids.points_at(g, j, i)

    ref = walker.count_steps_serial(*grids.points(g), 0.011, N_MAX)
    th, dth = grids.points(g)
    J, I = np.meshgrid(np.arange(32), np.arange(32), indexing="ij")
    pt, pd = grids.points_at(g, J, I)
    np.testing.assert_array_equal(pt, th)  # points_at is bit-identical to points inside the grid
    np.testing.assert_array_equal(pd, dth)
    big = run_tiles(compute, start, (32, 32), 16, 2, 20)
    assert big["computed"].all()
    np.testing.assert_array_equal(big["steps"], ref[0])
    np.testing.assert_array_equal(big["th"], ref[1])
    np.testing.assert_array_equal(big["fall"], ref[3])
    two = run_tiles(compute, start, (32, 32), 16, 2, 1)
    np.testing.assert_array_equal(two["steps"], ref[0])  # the smoke grid's features are thick enough
    c = two["computed"]
    np.testing.assert_array_equal(two["th"][c], ref[1][c])
    z = ~c & (ref[0] == 0)
    np.testing.assert_array_equal(two["th"][z], ref[1][z])
