"""walker.metrics on pictures with known answers: smooth and fractal boundaries, areas, entropies."""

import math

import numpy as np
import pytest

from walker import metrics as m


def unit_grid(n):
    x = (np.arange(n) + 0.5) / n  # cell centres of [0, 1]
    return x, np.meshgrid(x, x)


def disk(n, r=0.3, c=(0.5, 0.5)):
    x, (X, Y) = unit_grid(n)
    return x, (X - c[0]) ** 2 + (Y - c[1]) ** 2 < r**2


def weierstrass_labels(H, n=2048, b=1.5, seed=1, extra=4):
    """Labels y > W(x) for W(x) = sum_k b^(-k H) cos(b^k x + phase_k), x in [0, 2 pi).

    The graph of this Weierstrass function has box dimension D = 2 - H (Kaplan, Mallet-Paret and Yorke
    1984), so the uncertainty exponent of the two regions is alpha = 2 - D = H: a horizontal shift by eps
    changes the label where the oscillation of W over eps (~ eps^H) exceeds the distance to the graph.
    Octaves are kept down to `extra` octaves below the pixel so the graph is rough at every pixel scale.
    """
    x = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    dx = x[1] - x[0]
    N = int(np.ceil(np.log(1 / dx) / np.log(b))) + extra
    ph = np.random.default_rng(seed).uniform(0, 2 * np.pi, N + 1)
    W = sum(b ** (-k * H) * np.cos(b**k * x + ph[k]) for k in range(N + 1))
    A = 1.02 * np.abs(W).max()
    y = np.linspace(-A, A, n)
    return (y[:, None] > W[None, :]).astype(np.int8), dx


def test_uncertainty_exponent_smooth_disk():
    n = 1024
    _, d = disk(n)
    r = m.uncertainty_exponent(d, 1 / n)
    assert abs(r.alpha - 1.0) < max(3 * r.stderr, 0.01)
    assert abs(r.dimension - 1.0) < 0.01
    assert r.fit_range[0] == pytest.approx(1 / n) and len(r.eps) == len(r.f)
    # f(eps) for a disk of radius R: where the normal makes the angle t with the x axis the points
    # within eps max(|cos t|, |sin t|) of the circle (either side) are uncertain, an area of
    # 2 eps R * integral of max(|cos|, |sin|) over [0, 2 pi] = 2 eps R 4 sqrt(2), over the core area
    kmax = r.eps[-1] * n
    expect = 2 * r.eps * 0.3 * 4 * np.sqrt(2) / (1 - 2 * kmax / n) ** 2
    np.testing.assert_allclose(r.f, expect, rtol=0.05)


def test_uncertainty_exponent_weierstrass():
    # documented value alpha = H = 2 - D; finite-grid bias observed up to ~0.05 (0.49 +- 0.006 for
    # H = 0.5, 0.33 for H = 0.3, 0.65 for H = 0.7 with n = 2048, b = 1.5, fit over k >= 4)
    lab, dx = weierstrass_labels(0.5)
    ks = m.default_ks(lab.shape)
    r = m.uncertainty_exponent(lab, dx, ks, fit_range=(4, ks.max()))
    assert abs(r.alpha - 0.5) < 3 * r.stderr + 0.02
    assert abs(r.dimension - 1.5) < 3 * r.stderr + 0.02
    for H in (0.3, 0.7):
        lab, dx = weierstrass_labels(H)
        r = m.uncertainty_exponent(lab, dx, ks, fit_range=(4, ks.max()))
        assert abs(r.alpha - H) < 0.06
    # fractal boundaries are distinguished from smooth ones
    assert r.alpha < 0.8


def test_linear_region_stops_where_a_power_law_saturates():
    x = np.log(np.geomspace(1.0, 128.0, 12))
    y = np.where(x <= x[6], 0.5 * x, 0.5 * x[6] + 0.1 * (x - x[6]))  # slope 0.5, then 0.1
    assert m.linear_region(x, y) == (0, 6)
    assert m.linear_region(x, 0.7 * x + 1.0) == (0, 11)  # one straight line: all of it
    # equally wide regions: the first; and a drift within the tolerance of the first slope stays one
    assert m.linear_region([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 1.0, 2.0, 2.1, 2.2]) == (0, 2)
    assert m.linear_region(x, 0.5 * x + 0.01 * x**2) == (0, 11)
    assert m.linear_region(x, 0.5 * x + 0.01 * x**2, tol=0.05)[1] < 11
    for bad in (([0.0], [0.0]), ([0.0, 0.0], [1.0, 2.0]), ([0.0, 1.0], [np.nan, 1.0])):
        with pytest.raises(ValueError):
            m.linear_region(*bad)
    with pytest.raises(ValueError):
        m.linear_region(x, y, tol=1.0)


def test_uncertainty_exponent_of_a_thin_fractal_band_fits_its_scaling_range():
    # B is thin: a band 256 pixels high whose two edges are one Weierstrass graph (alpha = H = 0.5).
    # Once a shift makes the graph oscillate by the band's height, f(eps) saturates; a fit over every
    # shift is bent by that, the fit over the largest linear region is not.
    lab, dx = weierstrass_labels(0.5)
    above = lab.astype(bool)
    band = above & ~np.roll(above, 256, axis=0)
    ks = m.default_ks(band.shape)
    every = m.uncertainty_exponent(band, dx, ks)
    scaling = m.uncertainty_exponent(band, dx, ks, fit_range="linear")
    assert abs(scaling.alpha - 0.5) < 3 * scaling.stderr + 0.03
    assert abs(every.alpha - 0.5) > 0.08
    assert scaling.fit_range[0] == pytest.approx(dx) and scaling.fit_range[1] < every.fit_range[1] / 4
    # a smooth boundary is one region: the same fit as over every shift
    _, d = disk(1024)
    smooth, plain = (
        m.uncertainty_exponent(d, 1 / 1024, fit_range="linear"),
        m.uncertainty_exponent(d, 1 / 1024),
    )
    assert (smooth.alpha, smooth.fit_range) == (plain.alpha, plain.fit_range)
    with pytest.raises(ValueError):
        m.uncertainty_exponent(d, 1 / 1024, fit_range="largest")


def test_uncertainty_fit_is_least_squares_over_the_inclusive_range():
    """fit_uncertainty on noisy power-law fractions: slope and stderr are scipy's linregress of
    log f on log eps over exactly the shifts k_min..k_max (both ends included)."""
    from scipy.stats import linregress

    ks = np.array([1, 2, 3, 5, 8, 13, 21])
    f = 0.01 * ks**0.6 * np.exp(np.random.default_rng(4).normal(0.0, 0.05, ks.size))
    dx = 0.002
    for lo, hi in ((1, 21), (2, 13), (3, 8)):
        r = m.fit_uncertainty(ks, dx, f, fit_range=(lo, hi))
        sel = (ks >= lo) & (ks <= hi)
        ref = linregress(np.log(ks[sel] * dx), np.log(f[sel]))
        assert r.alpha == pytest.approx(ref.slope, rel=1e-12)
        assert r.stderr == pytest.approx(ref.stderr, rel=1e-10)
        assert r.fit_range == pytest.approx((lo * dx, hi * dx))
    two = m.fit_uncertainty(ks, dx, f, fit_range=(5, 8))  # two points: exact line, no stderr
    assert two.alpha == pytest.approx(np.log(f[4] / f[3]) / np.log(8 / 5)) and math.isnan(two.stderr)


def test_uncertainty_fraction_simple_and_errors():
    lab = np.zeros((20, 20), dtype=int)
    lab[:, 10:] = 1  # vertical edge between columns 9 and 10
    f = m.uncertainty_fraction(lab, [1, 2])
    # measured core: columns 2..17 (16 columns) for kmax = 2; uncertain columns: 2k of them
    np.testing.assert_allclose(f, [2 / 16, 4 / 16])
    with pytest.raises(ValueError):
        m.uncertainty_fraction(lab, [0])
    with pytest.raises(ValueError):
        m.uncertainty_fraction(lab, [10])
    with pytest.raises(ValueError):
        m.uncertainty_exponent(np.zeros((50, 50)), 0.1)  # f = 0 everywhere


def test_uncertainty_fraction_brute_force():
    lab = np.random.default_rng(3).integers(0, 3, (23, 17))
    ks = [1, 2, 4]
    kmax = 4
    expect = []
    for k in ks:
        unc = []
        for j in range(kmax, 23 - kmax):
            for i in range(kmax, 17 - kmax):
                nb = [lab[j + k, i], lab[j - k, i], lab[j, i + k], lab[j, i - k]]
                unc.append(any(v != lab[j, i] for v in nb))
        expect.append(np.mean(unc))
    np.testing.assert_allclose(m.uncertainty_fraction(lab, ks), expect)


def test_basin_entropy_smooth_vs_random():
    n = 500
    _, d = disk(n)
    smooth = m.basin_entropy(d.astype(int), 5)
    assert smooth.n_boxes == 100 * 100
    assert smooth.S_b < 0.05 and smooth.S_bb < math.log(2) and not smooth.fractal
    rnd = np.random.default_rng(0).integers(0, 2, (n, n))
    r = m.basin_entropy(rnd, 5)
    # 25 pixels per box: E[S] ~ ln 2 - 1/(2 * 25) (Miller-Madow bias)
    assert abs(r.S_b - math.log(2)) < 0.04 and r.S_b < math.log(2)
    assert r.n_boundary_boxes == r.n_boxes or r.S_bb >= r.S_b
    # three colours, random: S_b close to ln 3 and S_bb > ln 2 (the fractal criterion fires)
    r3 = m.basin_entropy(np.random.default_rng(1).integers(0, 3, (n, n)), 10)
    assert abs(r3.S_b - math.log(3)) < 0.02 and r3.fractal
    # a uniform picture has no boundary boxes
    # S_bb exactly ln 2 (one half/half boundary box) is not fractal: the criterion is S_bb > ln 2
    half = np.zeros((4, 8), dtype=int)
    half[:, :2] = 1
    e2 = m.basin_entropy(half, 4)
    assert e2.S_bb == math.log(2) and e2.n_boundary_boxes == 1 and not e2.fractal
    u = m.basin_entropy(np.ones((40, 40), dtype=int), 4)
    assert u.S_b == 0 and math.isnan(u.S_bb) and u.n_boundary_boxes == 0
    # exact value on a hand-made picture: one box half/half, one box 1/4, three uniform
    lab = np.zeros((4, 8), dtype=int)
    lab[:2, :2] = 1  # box (0,0): 4 of 16 pixels labelled 1
    lab[:, 4:6] = 1  # box (0,1): 8 of 16
    e = m.basin_entropy(lab, 4)
    h = lambda p: -(p * np.log(p) + (1 - p) * np.log(1 - p))  # noqa: E731
    assert e.S_b == pytest.approx((h(0.25) + h(0.5)) / 2)
    assert e.S_bb == pytest.approx((h(0.25) + h(0.5)) / 2) and e.n_boxes == 2


def test_step_classes():
    steps = np.array([0, 1, 2, 5, 50, 50])
    in_b = np.array([False, False, False, False, False, True])
    np.testing.assert_array_equal(m.step_classes(steps, in_b, 3), [0, 1, 2, 3, 3, 4])
    np.testing.assert_array_equal(m.step_classes(steps, in_b, 0), [0, 0, 0, 0, 0, 1])


def test_area_both_frames():
    # the unit-radius-0.3 disk centred at (theta1, theta1') = (0.5, -0.5), in both frames
    r, c = 0.3, (0.5, -0.5)
    n = 800
    th = np.linspace(0.1, 0.9, n, endpoint=False) + 0.4 / n
    dth = np.linspace(-0.9, -0.1, n, endpoint=False) + 0.4 / n
    T, D = np.meshgrid(th, dth)
    mask_s = (T - c[0]) ** 2 + (D - c[1]) ** 2 < r**2
    a_s = m.area(mask_s, th, dth, "section")
    u = np.linspace(-0.5, 0.5, n, endpoint=False) + 0.5 / n  # u = theta1 + theta1' around 0
    v = np.linspace(0.5, 1.5, n, endpoint=False) + 0.5 / n  # v = theta1 - theta1' around 1
    U, V = np.meshgrid(u, v)
    T2, D2 = 0.5 * (U + V), 0.5 * (U - V)
    mask_r = (T2 - c[0]) ** 2 + (D2 - c[1]) ** 2 < r**2
    a_r = m.area(mask_r, u, v, "rotated")
    exact = np.pi * r**2
    assert abs(a_s - exact) / exact < 2e-3 and abs(a_r - exact) / exact < 2e-3
    # a square in section coordinates, counted exactly
    sq = (T > 0.3) & (T < 0.5) & (D > -0.6) & (D < -0.2)
    assert m.area(sq, th, dth) == pytest.approx(0.2 * 0.4, rel=2e-3)
    with pytest.raises(ValueError):
        m.area(mask_s, th, dth, "polar")
    with pytest.raises(ValueError):
        m.area(mask_s.T[:-1], th, dth)


def test_area_with_error():
    """The error estimate of a disk's pixel count (1024^2 against 256^2) bounds the true error, the
    reference being the exact area pi r^2: measured error 3.6e-5 against the estimate 1.8e-4, and
    2.3e-5 against 6.0e-5 for the Richardson value (order 1). (An earlier version accepted any error
    below 1e-4 as well, which made the bound untested.)"""
    x_f, d_f = disk(1024)
    x_c, d_c = disk(256)
    a, err = m.area_with_error(d_f, x_f, x_f, d_c, x_c, x_c)
    exact = np.pi * 0.09
    assert abs(a - exact) <= err
    assert err == pytest.approx(abs(m.area(d_f, x_f, x_f) - m.area(d_c, x_c, x_c)))
    a_r, err_r = m.area_with_error(d_f, x_f, x_f, d_c, x_c, x_c, order=1)
    assert abs(a_r - exact) <= err_r
    assert err_r == pytest.approx(err / 3)
    assert a_r == pytest.approx(a + (a - m.area(d_c, x_c, x_c)) / 3)
    with pytest.raises(ValueError):
        m.area_with_error(d_c, x_c, x_c, d_f, x_f, x_f, order=1)


def test_width_profile_band_along_wcs():
    g = 0.011
    n = 1000
    th = np.linspace(0.1, 0.6, n, endpoint=False) + 0.25 / n
    dth = np.linspace(-0.7, -0.05, n, endpoint=False) + 0.325 / n
    T, D = np.meshgrid(th, dth)
    w = -2 * np.sin((T - g) / 2)
    normal = np.sqrt(1 + np.cos((T - g) / 2) ** 2)
    # a band of normal half-width h(theta1) = 0.01 + 0.02 theta1 above W^cs
    h = 0.01 + 0.02 * T
    band = (D - w < 0) & ((w - D) / normal < 2 * h)
    prof = m.width_profile(band, th, dth, "section", g, 10, theta1_range=(0.1, 0.6))
    expect = 2 * (0.01 + 0.02 * prof["theta1"])
    np.testing.assert_allclose(prof["width"], expect, rtol=0.05)
    np.testing.assert_allclose(prof["extent"], expect, atol=2 * (0.65 / n))
    assert np.all(prof["offset_max"] <= 0) and prof["count"].sum() == band.sum()
    # the band meets the grid's edge only at its left and right columns: the two end bins are clipped
    np.testing.assert_array_equal(prof["clipped"], [True] + [False] * 8 + [True])
    # the same band on a rotated grid
    u = np.linspace(-0.05, 0.05, 600, endpoint=False) + 0.05 / 600
    v = np.linspace(0.2, 1.2, 1000, endpoint=False) + 0.5 / 1000
    U, V = np.meshgrid(u, v)
    T2, D2 = 0.5 * (U + V), 0.5 * (U - V)
    w2 = -2 * np.sin((T2 - g) / 2)
    n2 = np.sqrt(1 + np.cos((T2 - g) / 2) ** 2)
    band2 = (D2 - w2 < 0) & ((w2 - D2) / n2 < 2 * (0.01 + 0.02 * T2))
    prof2 = m.width_profile(band2, u, v, "rotated", g, 5, theta1_range=(0.15, 0.55))
    np.testing.assert_allclose(prof2["width"], 2 * (0.01 + 0.02 * prof2["theta1"]), rtol=0.05)
    empty = m.width_profile(np.zeros_like(band), th, dth, "section", g, 4)
    assert np.all(np.isnan(empty["width"])) and np.all(empty["count"] == 0)


def test_distance_to_complement():
    n = 201
    x = np.linspace(-1, 1, n)
    X, Y = np.meshgrid(x, x)  # section frame: X = theta1, Y = theta1'
    mask = X**2 + Y**2 < 0.5**2
    res = m.distance_to_complement([0.0, 0.2, 0.9], [0.0, 0.0, 0.9], mask, X, Y)
    # nearest grid point with r >= 0.5: along the axis at distance 0.5 from the centre
    assert res.distance[0] == pytest.approx(0.5, abs=1e-12)
    assert res.distance[1] == pytest.approx(0.3, abs=1e-12)
    assert res.distance[2] == pytest.approx(0.0, abs=1e-12) and res.row[2] == res.col[2] == 190
    assert not mask[res.row[0], res.col[0]]
    assert np.hypot(res.theta1[1] - 0.2, res.dtheta1[1]) == pytest.approx(res.distance[1])
    # 1-D coordinates broadcast; brute force agrees
    r2 = m.distance_to_complement(0.1, -0.05, mask, x[None, :], x[:, None])
    comp = ~mask
    assert r2.distance == pytest.approx(np.min(np.hypot(X[comp] - 0.1, Y[comp] + 0.05)))
    r3 = m.distance_to_complement(0.1, -0.05, mask, x, x)  # 1-D axes of a section grid
    assert r3.distance == r2.distance and r3.row == r2.row and r3.col == r2.col
    # non-square grid: rows are theta1', columns theta1
    xs, ys = np.linspace(0, 1, 11), np.linspace(-1, 0, 21)
    mk = np.ones((21, 11), dtype=bool)
    mk[20, 0] = False  # (theta1, theta1') = (0, 0)
    r4 = m.distance_to_complement(0.3, -0.4, mk, xs, ys)
    assert r4.distance == pytest.approx(0.5) and (r4.row, r4.col) == (20, 0)
    assert (r4.theta1, r4.dtheta1) == (0.0, 0.0)
    # a point so far away that the k-d tree's squared distance overflows: still the true distance
    far = m.distance_to_complement([1e200], [0.0], mask, X, Y)
    assert far.distance[0] == pytest.approx(1e200, rel=1e-12) and not mask[far.row[0], far.col[0]]
    full = m.distance_to_complement([0.0], [0.0], np.ones_like(mask), X, Y)
    assert np.isinf(full.distance[0]) and full.row[0] == -1
