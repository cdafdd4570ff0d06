"""walker.robustness against independent answers: the Wada test on the Newton basins of z^3 - 1 (Wada)
and on stripes (not), the minimal fatal perturbation of sets with a known distance, the gait
sensitivity norm of a linear map in closed form (a discrete Lyapunov equation), local basin stability
of a disc against the exact area of two discs' intersection; on the walker: the linearized GSN against
its simulated walk, the fatal perturbation's independence of the scan step; outcomes and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import walker
from walker.integrate import (
    FALL_BACKWARD,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
)
from walker.models import controlled
from walker.robustness import (
    OUTCOME_BACKWARD,
    OUTCOME_FORWARD,
    OUTCOME_NONE,
    OUTCOME_WALKS,
    basin_stability_mc,
    fatal_push,
    first_fatal_radius,
    gait_sensitivity_norm,
    grid_basin_stability,
    linear_gsn,
    local_basin_stability,
    minimal_fatal_perturbation,
    minimal_fatal_radius,
    outcome_labels,
    outcome_shares,
    wada_test,
)

# ---------------------------------------------------------------------------------------------------
# Wada: the Newton basins of z^3 - 1 are Wada; three stripes are not.

ROOTS = np.exp(2j * np.pi * np.arange(3) / 3)


def newton_labels(points, n_iter=60):
    """The root of z^3 - 1 that Newton's method reaches from each ``(x, y)`` point (0, 1, 2; -1 when
    it meets z = 0 or has not converged)."""
    z = points[..., 0] + 1j * points[..., 1]
    with np.errstate(all="ignore"):
        for _ in range(n_iter):
            z = z - (z**3 - 1) / (3 * z**2)
    d = np.abs(z[..., None] - ROOTS)
    lab = np.argmin(d, axis=-1)
    bad = ~np.isfinite(z) | (np.min(d, axis=-1) > 1e-6)
    return np.where(bad, -1, lab)


def _grid(n, lo=-2.0, hi=2.0):
    x = walker.grid.cell_centres(lo, hi, n)
    xx, yy = np.meshgrid(x, x)
    return x, x, np.stack([xx, yy], axis=-1)


def test_wada_newton_basins_are_wada():
    x, y, pts = _grid(100)
    lab = newton_labels(pts)
    res = wada_test(lab, x=x, y=y, compute=newton_labels, q_max=7, ignore=-1)
    assert res.labels == (0, 1, 2)
    assert res.n_boundary > 100
    assert res.shares.shape == (8, 3)
    np.testing.assert_allclose(res.shares.sum(axis=1), 1.0)
    assert np.all(res.shares[:, 0] == 0.0)  # a boundary box sees two labels at least
    assert np.all(np.diff(res.w_all) >= 0.0)  # refinement only adds what a box sees
    # measured: 0.55, 0.72, 0.81, 0.88, 0.93, 0.96, 0.980, 0.989 (and 0.993, 0.995 at q = 8, 9)
    assert res.w_all[0] < 0.7 and res.w_all[-1] > 0.98
    assert res.wada and res.evaluations > 0


def test_wada_three_stripes_are_not():
    def stripes(points):
        return np.digitize(points[..., 0], [-0.51, 0.49])  # three stripes, no grid point on an edge

    x, y, pts = _grid(100)
    res = wada_test(stripes(pts), x=x, y=y, compute=stripes, q_max=6)
    assert res.labels == (0, 1, 2)
    assert res.n_boundary == 2 * 2 * 98  # two columns of boxes along each of two boundaries
    np.testing.assert_array_equal(res.w_all, 0.0)
    np.testing.assert_array_equal(res.shares[:, 1], 1.0)
    assert not res.wada


def test_wada_without_compute_is_the_grid_alone():
    x, y, pts = _grid(100)
    lab = newton_labels(pts)
    res = wada_test(lab, ignore=-1)
    assert res.shares.shape == (1, 3) and res.evaluations == 0
    full = wada_test(lab, x=x, y=y, compute=newton_labels, q_max=2, ignore=-1)
    np.testing.assert_array_equal(res.shares[0], full.shares[0])
    assert res.wada == (res.w_all[0] >= 0.95)


def test_wada_refinement_points_lie_on_the_segments():
    """At step q the new points are the odd multiples of 2^-q along the segments to the 8 neighbours:
    after q steps every box has seen 2^q - 1 points per segment, each once."""
    x, y, pts = _grid(12, 0.0, 1.0)
    lab = (pts[..., 0] > 0.5).astype(int)
    lab[0, 0] = 2  # a third label far from the boundary keeps N_A = 3: no box gets all of them
    seen = []

    def spy(points):
        seen.append(points.copy())
        return (points[:, 0] > 0.5).astype(int)

    res = wada_test(lab, x=x, y=y, compute=spy, q_max=3)
    nb = res.n_boundary  # 2 x 10 along the split, and the box at (1, 1) sees labels 0 and 2
    assert nb == 21 and not res.wada
    assert [len(s) for s in seen] == [8 * nb, 16 * nb, 32 * nb]
    h = x[1] - x[0]
    offs = np.concatenate(seen)
    # every new point is at a multiple of h/8 from the lattice, on a row, column or diagonal
    frac = (offs - x[0]) / (h / 8)
    np.testing.assert_allclose(frac, np.round(frac), atol=1e-9)
    assert res.evaluations == sum(len(s) for s in seen)


# ---------------------------------------------------------------------------------------------------
# Minimal fatal perturbation of sets at a known distance.


@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.03, -0.04)])
def test_mfp_of_a_disc(offset):
    """Fatal outside the disc of radius R around c; from c + offset (inside) the minimal radius is
    R - |offset| towards the offset (any direction from the centre)."""
    c, R, res = np.array([0.3, -0.2]), 0.1, 1e-5
    z = c + np.array(offset)

    def fatal(p):
        return np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) >= R

    r, d, radii, phis = minimal_fatal_radius(fatal, z, r_max=1.0, resolution=res, n_directions=32)
    dist = float(np.hypot(*offset))
    assert R - dist <= r <= R - dist + res
    assert abs(np.linalg.norm(d) - 1.0) < 1e-12
    if dist:
        # r(phi) = R - dist cos(phi - phi0) + O(dist^2): flat to ``res`` within sqrt(2 res / dist)
        assert (
            np.arccos(np.clip(np.dot(d, np.array(offset) / dist), -1, 1)) < math.sqrt(2 * res / dist) + 1e-3
        )
    else:
        assert np.all((radii >= R) & (radii <= R + res))
    assert radii.shape == phis.shape == (32,)


def test_mfp_of_a_strip():
    """Fatal where p_y >= a: the radius is a - point_y, straight up; per direction (a - y)/sin(phi)."""
    z, a, res = np.array([0.2, 0.1]), 0.25, 1e-6
    r, d, radii, phis = minimal_fatal_radius(
        lambda p: p[:, 1] >= a, z, r_max=2.0, resolution=res, scan_step=0.01, n_directions=64
    )
    assert a - z[1] <= r <= a - z[1] + res
    assert abs(d[0]) < math.sqrt(2 * res / (a - z[1])) + 1e-9 and d[1] > 0
    s = np.sin(phis)
    expect = np.where(s > (a - z[1]) / 2.0, (a - z[1]) / np.where(s > 0, s, 1), np.inf)
    fin = np.isfinite(expect)
    np.testing.assert_array_equal(np.isfinite(radii), fin)
    assert np.all((radii[fin] >= expect[fin]) & (radii[fin] <= expect[fin] + res))


def test_first_fatal_radius_none_within_r_max():
    r = first_fatal_radius(lambda p: np.zeros(len(p), bool), np.zeros(2), np.zeros(3), 0.1, 0.01, 1e-3)
    assert np.all(np.isinf(r))
    r, d, _, _ = minimal_fatal_radius(
        lambda p: np.zeros(len(p), bool), np.zeros(2), r_max=0.1, resolution=1e-3
    )
    assert math.isinf(r) and np.all(np.isnan(d))


def test_walker_mfp_does_not_depend_on_the_scan_step():
    """Halving the radial scan's step changes the walker's minimal fatal perturbation at gamma =
    0.011 by at most the resolution (no thin fatal set stepped over near the minimum)."""
    res = 2e-4
    a = minimal_fatal_perturbation(0.011, resolution=res, n_directions=16)
    b = minimal_fatal_perturbation(0.011, resolution=res, scan_step=4 * res, n_directions=16)
    assert 0.001 < a.radius < 0.005
    assert abs(a.radius - b.radius) <= res
    assert a.direction @ b.direction > 0.9


@pytest.mark.slow
def test_walker_mfp_fine_resolution_scan_step():
    """At resolution 1e-5 the fatal set near the minimum is layered (along 45 deg: fatal from 0.00202
    to 0.00204, safe to 0.00205, fatal again...): a scan step of 2e-4 steps over the first layer
    (measured 0.0020375 at 38 deg), the default 8 * resolution and its half agree (0.0020125, 45 deg)."""
    res = 1e-5
    a = minimal_fatal_perturbation(0.011, resolution=res)
    b = minimal_fatal_perturbation(0.011, resolution=res, scan_step=4 * res)
    assert abs(a.radius - b.radius) <= res
    assert 0.00201 <= a.radius <= 0.00203


# ---------------------------------------------------------------------------------------------------
# The gait sensitivity norm of a linear map, in closed form.


def _finite_sum(J, X, n):
    """sum_{k=0}^{n-1} J^k S (J^k)^T from the infinite sum X: X - J^n X (J^n)^T."""
    Jn = np.linalg.matrix_power(J, n)
    return X - Jn @ X @ Jn.T


@pytest.mark.parametrize("n_steps", [1, 2, 7, 40])
def test_linear_gsn_period_1_closed_form(n_steps):
    J = np.array([[0.3, -0.6], [0.5, 0.2]])  # eigenvalues 0.25 +- 0.55i: stable, rotating
    s, dtau0, g = np.array([0.7, -1.3]), 2.5, np.array([-0.9, 0.4])
    X = scipy.linalg.solve_discrete_lyapunov(J, np.outer(s, s))  # sum_k J^k s s^T (J^T)^k
    th = _finite_sum(J, X, n_steps)[0, 0]  # theta1 of x_1 .. x_N: e0 . J^k s, k = 0..N-1
    tau = g @ _finite_sum(J, X, n_steps - 1) @ g if n_steps > 1 else 0.0  # g . J^(n-1) s, n = 1..N-1
    expect = math.sqrt(dtau0**2 + tau + th)
    norm, dtau, dth = linear_gsn(J[None], s, dtau0, g[None], n_steps)
    assert norm == pytest.approx(expect, rel=1e-12)
    assert dtau.shape == dth.shape == (n_steps,)
    assert dtau[0] == dtau0 and dth[0] == s[0]


def test_linear_gsn_period_2_closed_form():
    """Period 2: e_{2k+1} = (J0 J1)^k s and e_{2k+2} = J1 (J0 J1)^k s (the n-th step from x_{n mod 2})."""
    J0 = np.array([[0.4, 0.9], [-0.3, 0.1]])
    J1 = np.array([[-0.2, 0.5], [0.6, 0.3]])
    s, dtau0 = np.array([0.2, 1.1]), -0.7
    g = np.array([[0.5, -0.3], [1.2, 0.8]])
    M = J0 @ J1
    assert np.max(np.abs(np.linalg.eigvals(M))) < 0.6
    X = scipy.linalg.solve_discrete_lyapunov(M, np.outer(s, s))
    Y = J1 @ X @ J1.T
    expect = math.sqrt(dtau0**2 + X[0, 0] + Y[0, 0] + g[1] @ X @ g[1] + g[0] @ Y @ g[0])
    norm, _, _ = linear_gsn(np.stack([J0, J1]), s, dtau0, g, 400)  # the tail: 0.55^400
    assert norm == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize(
    "gamma, model",
    [(0.009, None), (0.011, None), (0.011, controlled(hip_stiffness=0.5))],
    ids=["paper-0.009", "paper-0.011", "controlled-k0.5-0.011"],
)
def test_walker_gsn_linearization_matches_the_simulated_walk(gamma, model):
    r = gait_sensitivity_norm(gamma, model=model)
    assert r.stable and r.period == 1
    assert r.norm == pytest.approx(r.fd_norm, rel=1e-4)
    scale = np.max(np.abs(r.fd_dtau))
    np.testing.assert_allclose(r.dtau, r.fd_dtau, atol=1e-4 * scale)
    np.testing.assert_allclose(r.dtheta1, r.fd_dtheta1, atol=1e-4 * np.max(np.abs(r.fd_dtheta1)))


# ---------------------------------------------------------------------------------------------------
# Local basin stability of a disc-shaped basin: the area of two discs' intersection.


def lens_area(r, R, d):
    """The area of the intersection of discs of radii r and R whose centres are d apart."""
    if d >= r + R:
        return 0.0
    if d <= abs(R - r):
        return math.pi * min(r, R) ** 2
    a = r**2 * math.acos((d**2 + r**2 - R**2) / (2 * d * r))
    b = R**2 * math.acos((d**2 + R**2 - r**2) / (2 * d * R))
    c = 0.5 * math.sqrt((-d + r + R) * (d + r - R) * (d - r + R) * (d + r + R))
    return a + b - c


POINT = np.array([0.2, -0.3])
BASIN_R, BASIN_D = 0.01, 0.006
RADII = np.array([0.002, 0.005, 0.01, 0.02])


def _in_disc(p):
    centre = POINT + np.array([BASIN_D, 0.0])
    return np.hypot(p[..., 0] - centre[0], p[..., 1] - centre[1]) < BASIN_R


def test_basin_stability_mc_disc():
    res = basin_stability_mc(_in_disc, POINT, RADII, 20_000, seed=3)
    exact = np.array([lens_area(r, BASIN_R, BASIN_D) / (math.pi * r**2) for r in RADII])
    assert exact[0] == 1.0 and 0 < exact[-1] < exact[1] < 1
    se = np.sqrt(exact * (1 - exact) / 20_000)
    assert np.all(np.abs(res.probability - exact) <= 3 * se + 1e-12)
    np.testing.assert_allclose(res.error, np.sqrt(res.probability * (1 - res.probability) / 20_000))
    same = basin_stability_mc(_in_disc, POINT, RADII, 20_000, seed=3)
    np.testing.assert_array_equal(same.probability, res.probability)


def test_grid_basin_stability_disc():
    n = 801
    th = np.linspace(POINT[0] - 0.025, POINT[0] + 0.025, n)
    dth = np.linspace(POINT[1] - 0.025, POINT[1] + 0.025, n)
    tt, dd = np.meshgrid(th, dth)
    inb = _in_disc(np.stack([tt, dd], axis=-1))
    res = grid_basin_stability(inb, tt, dd, POINT, RADII[1:])
    exact = np.array([lens_area(r, BASIN_R, BASIN_D) / (math.pi * r**2) for r in RADII[1:]])
    assert np.all(res.error > 0)
    assert np.all(np.abs(res.probability - exact) <= res.error)
    assert np.all(res.n > 1000)


def test_walker_local_basin_stability():
    res = local_basin_stability(0.011, [0.005, 0.01], n_samples=300)
    assert res.method == "monte carlo"
    assert 0.6 < res.probability[0] <= 1.0 and 0.3 < res.probability[1] < res.probability[0]


# ---------------------------------------------------------------------------------------------------
# Outcomes.


def test_outcome_labels_and_shares():
    n_max = 50
    steps = np.array([50, 60, 3, 3, 0, 7, 7, 0, 12], dtype=np.int16)
    fall = np.array(
        [FALL_NONE, FALL_NONE, FALL_HIP_GROUND, FALL_CONTACT_AWAY, FALL_BACKWARD, FALL_TIMEOUT,
         FALL_HIP_GROUND, FALL_INVALID, FALL_BACKWARD],
        dtype=np.int8,
    )  # fmt: skip
    lab = outcome_labels(steps, fall, n_max)
    W, F, B, N = OUTCOME_WALKS, OUTCOME_FORWARD, OUTCOME_BACKWARD, OUTCOME_NONE
    np.testing.assert_array_equal(lab, [W, W, F, F, B, B, F, N, B])
    assert lab.dtype == np.int8
    sh = outcome_shares(lab)
    assert sum(sh.values()) == pytest.approx(1.0)
    assert list(sh.values()) == pytest.approx([2 / 8, 3 / 8, 3 / 8])
    assert outcome_labels(steps.reshape(3, 3), fall.reshape(3, 3), n_max).shape == (3, 3)


def test_outcome_labels_of_the_walker():
    th, dth = walker.grid.points("rotated", *walker.paper.ROTATED_WINDOW, (12, 12))
    steps, _, _, fall = walker.count_steps(th.ravel(), dth.ravel(), 0.011, 30)
    lab = outcome_labels(steps, fall, 30)
    assert set(np.unique(lab)) <= {OUTCOME_WALKS, OUTCOME_FORWARD, OUTCOME_BACKWARD, OUTCOME_NONE}
    np.testing.assert_array_equal(lab == OUTCOME_WALKS, steps >= 30)
    assert sum(outcome_shares(lab).values()) == pytest.approx(1.0)


# ---------------------------------------------------------------------------------------------------
# Bad input: one-line ValueErrors.


def _one_line(excinfo):
    assert "\n" not in str(excinfo.value)


@pytest.mark.parametrize(
    "call",
    [
        lambda: outcome_labels(np.zeros(3, int), np.zeros(4, int), 10),
        lambda: outcome_labels(np.zeros(3), np.zeros(3, int), 10),
        lambda: outcome_labels(np.zeros(3, int), np.zeros(3, int), 0),
        lambda: wada_test(np.zeros(10, int)),
        lambda: wada_test(np.zeros((10, 10))),
        lambda: wada_test(np.zeros((2, 10), int)),
        lambda: wada_test(np.zeros((10, 10), int)),  # one basin: no boundary
        lambda: wada_test(np.eye(10, dtype=int), compute=lambda p: p[:, 0] > 0),  # no axes
        lambda: wada_test(np.eye(10, dtype=int), x=np.arange(9.0), y=np.arange(10.0), compute=len),
        lambda: wada_test(np.eye(10, dtype=int), threshold=1.5),
        lambda: basin_stability_mc(_in_disc, POINT, [-0.01], 10),
        lambda: basin_stability_mc(_in_disc, POINT, [0.0], 10),
        lambda: basin_stability_mc(_in_disc, POINT, [0.01], 0),
        lambda: basin_stability_mc(_in_disc, [0.1, 0.2, 0.3], [0.01], 10),
        lambda: grid_basin_stability(np.zeros((3, 3), bool), np.zeros((3, 3)), np.zeros((3, 3)), POINT, [-1]),
        lambda: grid_basin_stability(np.zeros((3, 3), bool), np.zeros((3, 4)), np.zeros((3, 3)), POINT, [1]),
        lambda: grid_basin_stability(np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)), POINT, [1]),
        lambda: minimal_fatal_radius(lambda p: p[:, 0] > 1, np.zeros(2), r_max=-1, resolution=1e-3),
        lambda: minimal_fatal_radius(lambda p: p[:, 0] > 1, np.zeros(2), r_max=1, resolution=2.0),
        lambda: minimal_fatal_perturbation(0.011, point=np.zeros((3, 3))),
        lambda: minimal_fatal_perturbation(0.011, point=np.zeros((0, 2))),
        lambda: minimal_fatal_perturbation(0.011, resolution=-1e-4),
        lambda: minimal_fatal_perturbation(0.011, n_max=0),
        lambda: minimal_fatal_perturbation(0.2),
        lambda: fatal_push(0.011, [1.0]),
        lambda: fatal_push(0.011, [-0.1]),
        lambda: fatal_push(0.011, []),
        lambda: fatal_push(0.011, [0.5], resolution=0.0),
        lambda: gait_sensitivity_norm(0.011, n_steps=0),
        lambda: gait_sensitivity_norm(0.011, fd_step=-1e-5),
        lambda: local_basin_stability(0.011, [-0.01]),
        lambda: local_basin_stability(0.011, [0.01], n_samples=0),
    ],
)
def test_bad_input(call):
    with pytest.raises(ValueError) as exc:
        call()
    _one_line(exc)


def test_unstable_gait_needs_a_point():
    """At gamma = 0.016 the period-1 gait is unstable: a perturbation measure of it measures nothing."""
    for call in (
        lambda: minimal_fatal_perturbation(0.016),
        lambda: fatal_push(0.016, [0.5]),
        lambda: local_basin_stability(0.016, [0.01]),
    ):
        with pytest.raises(ValueError, match="unstable") as exc:
            call()
        _one_line(exc)
