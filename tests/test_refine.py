"""Boundary refinement (walker.refine): exact where its safety rule promises, on synthetic labels and
on the smoke grid with the real kernel."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.config import grids
from walker.refine import audit_summary, coarse_span, levels, refine_tile, unresolved_pairs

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
    cj, ci = (chunk, chunk) if np.isscalar(chunk) else chunk
    for j0 in range(0, shape[0], cj):
        for i0 in range(0, shape[1], ci):
            r = refine_tile(compute, start, (j0, j0 + cj), (i0, i0 + ci), refine, margin, N_MAX)
            sl = (slice(j0, j0 + cj), slice(i0, i0 + ci))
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


def test_coarse_span_and_levels():
    assert coarse_span(0, 16, 4, 1) == (-1, 5)
    assert coarse_span(16, 32, 4, 0) == (4, 8)
    assert list(levels(8)) == [(8, 4), (4, 2), (2, 1)]
    assert list(levels(12)) == [(12, 6), (6, 3), (3, 1)]
    assert list(levels(5)) == [(5, 1)] and list(levels(1)) == []


def test_unresolved_pairs_sees_diagonal_neighbours():
    lab = np.zeros((4, 4), int)
    lab[1, 1] = 1
    comp = np.zeros((4, 4), bool)
    comp[1, 1] = True
    bad = unresolved_pairs(lab, comp)
    assert bad[0:3, 0:3].all() and bad.sum() == 9  # the point and its 8 neighbours (diagonals too)
    comp[0:3, 0:3] = True
    assert not unresolved_pairs(lab, comp).any()


def random_field(seed, shape, n_labels=4, scale=6.0, dots=40):
    """Labels from thresholded smooth noise (blobs, stripes, thin necks at every angle) plus isolated
    points: a field with every kind of feature, safe and unsafe."""
    from scipy.ndimage import gaussian_filter

    rng = np.random.default_rng(seed)
    f = gaussian_filter(rng.standard_normal(shape), scale)
    f = (f - f.mean()) / f.std()
    lab = np.digitize(f, np.linspace(-1.2, 1.2, n_labels - 1)).astype(np.int16)
    lab[rng.integers(0, shape[0], dots), rng.integers(0, shape[1], dots)] = n_labels + 1
    lab[lab == n_labels - 1] = N_MAX  # one label plays B
    return lab


def field_compute(lab):
    """``compute`` over integer indices for a fixed label array; the lattice beyond it is label 0."""

    def fn(j, i):
        j, i = np.asarray(j), np.asarray(i)
        inside = (j >= 0) & (j < lab.shape[0]) & (i >= 0) & (i < lab.shape[1])
        return np.where(inside, lab[np.clip(j, 0, lab.shape[0] - 1), np.clip(i, 0, lab.shape[1] - 1)], 0)

    return synthetic(fn)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("refine", "margin"), [(2, 0), (4, 0), (4, 1), (8, 0), (6, 1)])
def test_invariant_and_its_consequence_on_random_fields(seed, refine, margin):
    """In every tile and over the whole grid: no two 8-adjacent points of different labels unless
    both were computed; hence a wrong point lies only in a label region (8-connected, within the
    tile, and within the grid) without any computed point -- and the kernel ran on the lattice and
    on far fewer points than the tile."""
    from scipy.ndimage import label as components

    shape, chunk = (96, 96), 48
    truth = random_field(seed, shape)
    compute, start = field_compute(truth)
    s = full(compute, shape)[0]
    for j0 in range(0, shape[0], chunk):
        for i0 in range(0, shape[1], chunk):
            r = refine_tile(compute, start, (j0, j0 + chunk), (i0, i0 + chunk), refine, margin, N_MAX)
            tl = s[j0 : j0 + chunk, i0 : i0 + chunk]
            assert not unresolved_pairs(r.steps, r.computed).any()
            assert np.all(r.steps[r.computed] == tl[r.computed])
            on_lattice = np.ix_(
                np.arange(j0, j0 + chunk) % refine == 0, np.arange(i0, i0 + chunk) % refine == 0
            )
            assert r.computed[on_lattice].all()
            wrong = r.steps != tl
            for v in np.unique(tl[wrong]):
                comp, n = components(tl == v, structure=np.ones((3, 3)))
                for k in np.unique(comp[wrong & (tl == v)]):
                    assert not r.computed[comp == k].any()  # an untouched region, all of it wrong
                    assert np.all(wrong[comp == k])
    # across tile seams too (every tile computes its border): the whole grid keeps the invariant,
    # and a wrong point lies only in a label region of the whole grid without any computed point
    out = run_tiles(compute, start, shape, chunk, refine, margin)
    assert not unresolved_pairs(out["steps"], out["computed"]).any()
    seams = (np.arange(shape[0]) % chunk == 0) | (np.arange(shape[0]) % chunk == chunk - 1)
    assert out["computed"][seams].all() and out["computed"][:, seams].all()
    wrong = out["steps"] != s
    for v in np.unique(s[wrong]):
        comp, n = components(s == v, structure=np.ones((3, 3)))
        for k in np.unique(comp[wrong & (s == v)]):
            assert not out["computed"][comp == k].any() and np.all(wrong[comp == k])
    # the isolated points are the unsafe case: some are missed, never anything else
    assert out["computed"].mean() < 0.75


@pytest.mark.parametrize("seed", range(3))
def test_bisection_computes_centres_and_disagreeing_sides_only(seed, monkeypatch):
    """R = 2, M = 0: one level, from the exact lattice. It computes, in the tile (nothing outside it), the
    centre of every cell whose four corners disagree and the midpoint of every side whose two ends
    disagree -- exactly those, so every one of them lies next to a boundary (it neighbours the
    corners that disagree); a midpoint between agreeing ends is left to growth."""
    import walker.refine as refine_mod

    truth = random_field(seed, (64, 64))
    compute, start = field_compute(truth)
    in_level, seen = [False], []
    level = refine_mod._level

    def spy(*args):
        in_level[0] = True
        try:
            return level(*args)
        finally:
            in_level[0] = False

    def tracked(j, i):
        if in_level[0]:
            seen.extend(zip(np.asarray(j).tolist(), np.asarray(i).tolist(), strict=True))
        return compute(j, i)

    monkeypatch.setattr(refine_mod, "_level", spy)
    r = refine_tile(tracked, start, (0, 64), (0, 64), 2, 0, N_MAX)

    def lab(j, i):
        return int(compute(np.array([j]), np.array([i]))[0][0])

    expected = set()
    for j in range(64):  # the tile
        for i in range(64):
            if j % 2 and i % 2:
                corners = {lab(j + a, i + b) for a in (-1, 1) for b in (-1, 1)}
                if len(corners) > 1:
                    expected.add((j, i))
            elif j % 2 and lab(j - 1, i) != lab(j + 1, i):
                expected.add((j, i))
            elif i % 2 and lab(j, i - 1) != lab(j, i + 1):
                expected.add((j, i))
    assert set(seen) == expected and len(seen) == len(expected)
    padded = np.pad(truth, 2)  # the lattice beyond the field is label 0 (field_compute)
    edge = unresolved_pairs(padded, np.zeros(padded.shape, bool))
    assert all(edge[j + 2, i + 2] for j, i in seen)
    # the midpoints between agreeing ends of cells that disagree exist here, and were not computed
    # by the level (growth computes those of them that lie next to another label)
    skipped = [
        (j, i)
        for j in range(1, 63, 2)
        for i in range(0, 64, 2)
        if lab(j - 1, i) == lab(j + 1, i)
        and len({lab(j + a, i + b) for a in (-1, 1) for b in (-1, 1) if 0 <= i + b < 64}) > 1
    ]
    assert skipped and not set(skipped) & set(seen)
    assert not unresolved_pairs(r.steps, r.computed).any()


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


def test_thin_slit_between_sample_rows_is_missed_inside_a_tile_found_from_a_border_or_sample_row():
    R = 4

    def inner(j, i):  # one point wide on row 42 (between sample rows 40 and 44), inside tile (32, 32)
        return np.where((j == 42) & (i >= 36) & (i < 60), 7, 0)

    compute, start = synthetic(inner)
    shape = (64, 128)
    s = full(compute, shape)[0]
    out = run_tiles(compute, start, shape, 32, R, 1)
    # the documented unsafe case: a slit thinner than R between two sample rows that meets no
    # sample and no tile border is missed
    assert np.all(out["steps"][42, 36:60] == 0) and np.all(s[42, 36:60] == 7)

    def crossing(j, i):  # the same slit, but it crosses tile borders (columns 31 | 32, 63 | 64, ...)
        return np.where((j == 42) & (i < 100), 7, 0)

    def on_row(j, i):  # on a sample row (row 44), inside one tile
        return np.where((j == 44) & (i >= 36) & (i < 60), 7, 0)

    for fn in (crossing, on_row):
        compute, start = synthetic(fn)
        s = full(compute, shape)[0]
        out = run_tiles(compute, start, shape, 32, R, 1)
        np.testing.assert_array_equal(out["steps"], s)


def test_slanted_thin_slit_is_followed_from_wherever_it_meets_a_sample():
    R = 4

    def slanted(j, i):  # one point wide, rising one row every 16 columns: meets a sample row every 64
        return np.where(j == 3 + i // 16, 7, 0)

    compute, start = synthetic(slanted)
    shape = (64, 256)
    s = full(compute, shape)[0]
    out = run_tiles(compute, start, shape, 64, R, 0)
    np.testing.assert_array_equal(out["steps"], s)  # growth runs along it between sample rows
    assert out["computed"].mean() < 0.2


def test_thin_slit_joined_to_a_sampled_region_is_followed_to_its_tip_within_the_tile():
    R = 4

    def slit(j, i):  # a block of label 7 with samples in it, and a slit leaving it on row 42
        block = (j >= 36) & (j < 49) & (i >= 100)
        return np.where(block | ((j == 42) & (i >= 30)), 7, 0)

    compute, start = synthetic(slit)
    shape = (64, 128)
    s = full(compute, shape)[0]
    one = run_tiles(compute, start, shape, (64, 128), R, 0)
    np.testing.assert_array_equal(one["steps"], s)
    # with two tiles the slit enters the left one between samples, joined to its block only in the
    # right one: the left tile computes its border, meets the slit there and follows it
    two = run_tiles(compute, start, shape, 64, R, 0)
    np.testing.assert_array_equal(two["steps"], s)


def test_one_point_wide_diagonal_line_is_followed():
    def diagonal(j, i):  # 8-connected only: meets a sample every 8 points, or (i == j + 1) never
        return np.where((i == j) | ((j > 40) & (j == 88 - i)), 5, np.where(i == j + 1, 6, 0))

    compute, start = synthetic(diagonal)
    shape = (96, 96)
    s = full(compute, shape)[0]
    out = run_tiles(compute, start, shape, 48, 8, 0)
    # the anti-diagonal enters tile (0, 0) only across its border; the line of 6 never meets a sample
    # but runs beside the line of 5, so growth finds it too
    np.testing.assert_array_equal(out["steps"], s)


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


def _slit_case():
    def slit(j, i):  # one point wide between sample rows (R = 4), inside tile rows 32-63, columns
        return np.where((j == 42) & (i >= 6) & (i < 58), 7, 0)  # 0-63: missed without an audit

    return synthetic(slit), (64, 128)


def test_audit_of_every_filled_point_finds_exactly_the_wrong_ones():
    (compute, start), shape = _slit_case()
    s = full(compute, shape)[0]
    plain = refine_tile(compute, start, (32, 64), (0, 64), 4, 1, N_MAX)
    assert np.all(plain.audit == 0) and np.all(plain.steps[10] == 0)  # the slit (row 42) is missed
    all_ = refine_tile(compute, start, (32, 64), (0, 64), 4, 1, N_MAX, audit=1.0)
    tl = s[32:64, 0:64]
    np.testing.assert_array_equal(all_.steps, tl)
    assert all_.computed.all()
    np.testing.assert_array_equal(all_.audit == 2, ~plain.computed & (plain.steps != tl))
    np.testing.assert_array_equal(all_.audit == 1, ~plain.computed & (plain.steps == tl))


def test_partial_audit_recovers_a_missed_feature_it_hits_and_is_reproducible():
    def slits(j, i):  # in each 32-column tile, one slit of 24 points that touches no tile border
        return np.where((j == 42) & (i % 32 >= 4) & (i % 32 < 28), 7, 0)

    compute, start = synthetic(slits)
    s = full(compute, (64, 128))[0]
    hits = 0
    for i0 in range(0, 128, 32):
        a = refine_tile(compute, start, (32, 64), (i0, i0 + 32), 4, 0, N_MAX, audit=0.15)
        b = refine_tile(compute, start, (32, 64), (i0, i0 + 32), 4, 0, N_MAX, audit=0.15)
        np.testing.assert_array_equal(a.audit, b.audit)  # seeded by the tile: the same draws
        tl = s[32:64, i0 : i0 + 32]
        assert not unresolved_pairs(a.steps, a.computed).any()  # the invariant holds after it
        assert np.all(a.computed[a.audit > 0]) and np.all(a.steps[a.audit > 0] == tl[a.audit > 0])
        drawn_on_slit = (a.audit > 0) & (tl == 7)
        np.testing.assert_array_equal(a.audit == 2, drawn_on_slit)  # nothing else was wrong
        if drawn_on_slit.any():  # growth from the hit follows the slit through the whole tile
            hits += 1
            np.testing.assert_array_equal(a.steps, tl)
    assert hits >= 2  # 24 slit points a tile, 15 %: a miss is possible, but not in most tiles


def test_audit_summary_bounds():
    codes = np.zeros((100, 100), np.int8)
    codes.flat[:1000] = 1
    a = audit_summary(codes, 0.1)
    assert (a.drawn, a.wrong, a.rate) == (1000, 0, 0.0)
    assert a.rate_upper == pytest.approx(1 - 0.05 ** (1 / 1000), rel=1e-9)  # zero hits: closed form
    assert a.grid_fraction == 0.0
    assert a.grid_fraction_upper == pytest.approx(a.rate_upper * 1000 / 0.1 / 1e4)
    codes.flat[:4] = 2
    a = audit_summary(codes, 0.1)
    assert a.wrong == 4 and a.rate == 4 / 1000 and a.grid_fraction == pytest.approx(4 / 0.1 / 1e4)
    from scipy.stats import binom

    assert binom.cdf(4, 1000, a.rate_upper) == pytest.approx(0.05, rel=1e-6)  # Clopper-Pearson
    assert np.isnan(audit_summary(np.zeros(10), 0.5).rate)
    with pytest.raises(ValueError, match="probability"):
        audit_summary(codes, 0.0)
    with pytest.raises(ValueError, match="probability"):
        refine_tile(*_slit_case()[0], (0, 32), (0, 32), 4, 0, N_MAX, audit=1.5)


@pytest.mark.parametrize("seed", range(3))
def test_audit_keeps_the_invariant_and_only_lowers_the_error_on_random_fields(seed):
    shape, chunk = (96, 96), 48
    truth = random_field(seed, shape, dots=120)
    compute, start = field_compute(truth)
    s = full(compute, shape)[0]
    wrong_plain = wrong_audit = drawn = 0
    for j0 in range(0, shape[0], chunk):
        for i0 in range(0, shape[1], chunk):
            args = (compute, start, (j0, j0 + chunk), (i0, i0 + chunk), 4, 0, N_MAX)
            plain, aud = refine_tile(*args), refine_tile(*args, audit=0.3)
            tl = s[j0 : j0 + chunk, i0 : i0 + chunk]
            assert not unresolved_pairs(aud.steps, aud.computed).any()
            assert np.all(aud.steps[aud.computed] == tl[aud.computed])
            assert np.all(plain.computed <= aud.computed)  # the audit only adds computed points
            wrong = plain.steps != tl
            np.testing.assert_array_equal(aud.audit == 2, (aud.audit > 0) & wrong)
            assert np.all((aud.steps != tl) <= wrong)  # it corrects, never spoils
            wrong_plain, wrong_audit = wrong_plain + wrong.sum(), wrong_audit + (aud.steps != tl).sum()
            drawn += np.count_nonzero(aud.audit)
    assert wrong_plain > 0 and wrong_audit < wrong_plain and drawn > 0
