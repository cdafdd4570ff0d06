"""The paper's linearized U^-1 (walker.linearized): the reduction, the root choice and the claims on PQ.

References independent of walker.linearized: :func:`paper_solution` solves the paper's five equations
(theta1_D)-(Kcos0) again, in complex form, with a root scan 5x finer than walker's; the solutions are
integrated as trajectories of the linearized equations with scipy's DOP853; the fold of the branch
is located by its own Newton solve; the C1-C2 relation of the literal reading is the exact closed
form of the segment's definition; the true steps of ``nonlinear_check`` are compared with the scipy
reference integrator (tests/reference.py).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import ref_heelstrike, ref_stride
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

import walker
from walker import linearized as lin

G = lin.PQ_GAMMA


def _paper_terms(delta, C1, C2, gamma):
    """theta1(-Delta), theta1'(-Delta) (eqs. theta1_D, dtheta1_D) and K exp(i(phi - Delta)) from
    eqs. (KcosDelta) + i (KsinDelta); and the right-hand side of (Kcos0)."""
    th = C1 * np.exp(-delta) + C2 * np.exp(delta) + gamma
    dth = C1 * np.exp(-delta) - C2 * np.exp(delta)
    w = (1.5 * th + 0.5 * gamma) - 1j * dth * (0.5 - np.cos(2.0 * th))
    return th, dth, w, 1.5 * (C1 + C2 + 4.0 * gamma / 3.0)


def _paper_equation(delta, C1, C2, gamma):
    """(Kcos0) with K, phi eliminated: Re(K exp(i phi)) - 3/2 (C1 + C2 + 4 gamma/3)."""
    _, _, w, c = _paper_terms(delta, C1, C2, gamma)
    return (w * np.exp(1j * delta)).real - c


def paper_solution(C1, C2, gamma, step=1e-3, delta_max=lin.DELTA_MAX):
    """The smallest root Delta in (0, delta_max] of the paper's equations with theta1(-Delta) > 0
    (condition start_3), by a sign-change scan of spacing ``step`` (walker's is 5x coarser) and
    brentq. Returns ``(delta, phi, K, theta1_start, dtheta1_start, d, ratio)`` with d the distance of
    (theta1(-Delta), theta1'(-Delta)) to E^cu (theta1 - gamma = theta1') and the ratio of eq.
    (dt_D_div_dt); NaN when there is no root."""
    grid = np.arange(step, delta_max + 0.5 * step, step)
    f = _paper_equation(grid, C1, C2, gamma)
    th = _paper_terms(grid, C1, C2, gamma)[0]
    for i in np.nonzero((np.sign(f[:-1]) != np.sign(f[1:])) & (th[1:] > 0))[0]:
        r = brentq(_paper_equation, grid[i], grid[i + 1], args=(C1, C2, gamma), xtol=1e-15, rtol=1e-15)
        t, dt, w, _ = _paper_terms(r, C1, C2, gamma)
        if t > 0:
            d = abs(t - gamma - dt) / math.sqrt(2.0)
            return r, r + np.angle(w), abs(w), t, dt, d, -dt / (t + gamma / 3.0)
    return (math.nan,) * 7


@pytest.fixture(scope="module")
def pq():
    return lin.along_segment(G, 201)


@pytest.fixture(scope="module")
def branch(pq):
    """The points of PQ on the branch of smallest roots continued from the large-C2 end."""
    return {k: v[pq["on_branch"]] for k, v in pq.items()}


@settings(max_examples=50, deadline=None)
@given(st.floats(-0.6, -0.01), st.floats(-0.8, 0.0))
def test_c1_c2_round_trip(theta1, dtheta1):
    C1, C2 = lin.c1_c2(theta1, dtheta1, G)
    t, d = lin.from_c1_c2(C1, C2, G)
    assert abs(t - theta1) < 1e-15 and abs(d - dtheta1) < 1e-15
    # sqrt(2) |C2| is the distance to E^cu: theta1 - gamma = theta1'
    assert math.isclose(math.sqrt(2) * abs(C2), abs(theta1 - G - dtheta1) / math.sqrt(2), abs_tol=1e-15)


def test_residuals_on_pq(pq, branch):
    sol = lin.LinearizedSolution(*(pq[k] for k in lin.LinearizedSolution._fields))
    assert np.all(np.isfinite(branch["delta"]))
    res = lin.residuals(pq["C1"], pq["C2"], G, sol)
    assert res.shape == (5, 201)
    assert np.nanmax(np.abs(res)) < 1e-10
    ok = np.isfinite(pq["delta"])
    assert np.all(pq["delta"][ok] > 0) and np.all(pq["theta1_start"][ok] > 0)  # condition start_3
    np.testing.assert_allclose(pq["d"], np.sqrt(2) * pq["C2"] * np.exp(pq["delta"]), rtol=1e-14)
    # d is the distance of (theta1(-D), theta1'(-D)) to E^cu
    dist = np.abs(pq["theta1_start"] - G - pq["dtheta1_start"]) / np.sqrt(2)
    np.testing.assert_allclose(pq["d"], dist, rtol=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.floats(-0.5, -0.05), st.floats(1e-6, 0.1))
def test_residuals_random(C1, C2):
    """Random (C1, C2): a solution solves the five equations to 1e-10 and satisfies the side
    conditions; where walker finds no root, every field is NaN and the independent 5x finer scan
    (paper_solution) finds none either."""
    s = lin.solve(C1, C2, G)
    if not math.isfinite(s.delta):
        assert all(math.isnan(v) for v in s)
        assert math.isnan(paper_solution(C1, C2, G)[0])
        return
    assert np.max(np.abs(lin.residuals(C1, C2, G, s))) < 1e-10
    assert s.theta1_start > 0 and 0 < s.delta <= lin.DELTA_MAX and s.K >= 0
    assert abs(s.phi - s.delta) < math.pi / 2  # a > 0 when theta1(-Delta) > 0


FIELDS = ("delta", "phi", "K", "theta1_start", "dtheta1_start", "d", "ratio")


def test_solution_on_pq_equals_an_independent_root_scan():
    """On 101 points of PQ every field of walker's solution equals paper_solution's (the paper's
    equations solved again, scan 5x finer, d and the ratio from their definitions) to 1e-12, NaN at
    the same points (measured: 5e-14 on K, 9e-16 on Delta)."""
    pq = lin.along_segment(G, 101)
    ref = np.array([paper_solution(a, b, G) for a, b in zip(pq["C1"], pq["C2"], strict=True)])
    for k, name in enumerate(FIELDS):
        np.testing.assert_allclose(pq[name], ref[:, k], rtol=1e-12, atol=1e-12, equal_nan=True, err_msg=name)
    assert np.isfinite(ref[:, 0]).sum() > 80


def test_solutions_are_trajectories_of_the_linearized_equations(branch):
    """The linearized motion (theta1'' = theta1 - gamma, theta2'' = -(theta2 - theta1 + gamma)),
    integrated with DOP853 (rtol = atol = 1e-13) for a time Delta from walker's Theta(-Delta) on T(H)
    (theta2 = 2 theta1, theta2' = theta1' (1 - cos 2 theta1): eqs. start_1, start_2), arrives at the PQ
    point it was solved for and on H (theta2 = 2 theta1), to 1e-10: the closed forms and the
    reduction are checked without using them."""

    def f(t, y):
        return [y[1], y[0] - G, y[3], -(y[2] - y[0] + G)]

    for i in np.linspace(0, branch["delta"].size - 1, 12).astype(int):
        th, dth = branch["theta1_start"][i], branch["dtheta1_start"][i]
        y0 = [th, dth, 2.0 * th, dth * (1.0 - math.cos(2.0 * th))]
        sol = solve_ivp(f, (0.0, branch["delta"][i]), y0, method="DOP853", rtol=1e-13, atol=1e-13)
        end = sol.y[:, -1]
        assert abs(end[0] - branch["theta1_h"][i]) < 1e-10 and abs(end[1] - branch["dtheta1_h"][i]) < 1e-10
        assert abs(end[2] - 2.0 * end[0]) < 1e-10


def _pq_point(x):
    """The "swapped" reading of PQ (walker.linearized.segment_pq's docstring) at theta1'+ = x:
    theta1- = 0.86 x - 0.037, theta1'- = x / cos(2 theta1-); returns (C1, C2) there (eq. c1_c2)."""
    th = 0.86 * x - 0.037
    dth = x / math.cos(2.0 * th)
    return 0.5 * (th - G + dth), 0.5 * (th - G - dth)


def test_branch_ends_at_the_fold(pq, branch):
    """The branch of smallest roots ends where two roots merge (the paper's "singularity": its curves
    begin at C2 "around 0.004", 0.0038 < C2): located independently as the solution of
    F = dF/dDelta = 0 (F: the paper's equation, along PQ; fsolve, dF/dDelta by central differences),
    at C2 = 0.0048. walker's last branch point lies above it by less than one PQ spacing in C2."""
    last = int(np.argmin(branch["C2"]))
    x_last = float(branch["dtheta1_h"][last] * math.cos(2.0 * branch["theta1_h"][last]))

    def eqs(v):
        delta, x = v
        C1, C2 = _pq_point(x)
        h = 1e-6
        fp, fm = (_paper_equation(delta + s, C1, C2, G) for s in (h, -h))
        return [_paper_equation(delta, C1, C2, G), (fp - fm) / (2 * h)]

    (delta_f, x_f), info, ok, msg = fsolve(eqs, [branch["delta"][last], x_last], full_output=True, xtol=1e-13)
    assert ok == 1, msg
    C2_fold = _pq_point(x_f)[1]
    spacing = np.max(np.abs(np.diff(pq["C2"])))
    assert C2_fold <= branch["C2"][last] <= C2_fold + spacing, (C2_fold, branch["C2"][last], spacing)
    assert abs(C2_fold - 0.004) < 0.001  # the paper: "around 0.004"


def test_smallest_root_is_chosen():
    # no root of the scalar equation with theta1(-Delta) > 0 below the returned Delta
    C1, C2 = -0.3, 0.02
    s = lin.solve(C1, C2, G)
    grid = np.linspace(1e-4, s.delta - 1e-6, 20001)
    f = lin._scalar(grid, C1, C2, G)
    th = lin._terms(grid, C1, C2, G)[0]
    pos = th > 0
    assert not np.any((np.sign(f[:-1]) != np.sign(f[1:])) & pos[:-1] & pos[1:])


def test_delta_increases_as_c2_decreases_and_diverges(branch):
    o = np.argsort(branch["C2"])
    assert np.all(np.diff(branch["delta"][o]) < 0)
    # C2 -> 0: the smallest admissible root runs off to infinity (roughly like -log C2)
    C2 = 10.0 ** -np.arange(4, 13, 2.0)
    d = lin.solve(-0.21, C2, G).delta
    assert np.all(np.diff(d) > 0)
    assert d[-1] > 20.0
    # the paper's lower bound C2 exp(Delta) >= |C1 + C2 + 4 gamma/3| / sqrt(2) - 4 gamma/3
    bound = np.log((abs(-0.21 + C2 + 4 * G / 3) / np.sqrt(2) - 4 * G / 3) / C2)
    assert np.all(d >= bound)


def test_paper_claims_on_pq(pq, branch):
    """The paper's claims on PQ, on walker's solution (equal to the independent one:
    test_solution_on_pq_equals_an_independent_root_scan); the bounds are the paper's printed values."""
    # the singularity: the branch stops before PQ reaches C2 ~ 0 (E^cu); where it stops:
    # test_branch_ends_at_the_fold
    assert pq["C2"].min() < 0.001 and branch["C2"].min() > 0.0038
    assert not pq["on_branch"][-1] and pq["on_branch"][0]
    # pi/2 < phi < 3 pi/2 (K cos phi < 0 since C1 + C2 + 4 gamma/3 < 0 on PQ); phi passes pi
    assert np.all((branch["phi"] > np.pi / 2) & (branch["phi"] < 3 * np.pi / 2))
    assert branch["phi"].max() > np.pi
    # eq. (dt_D_div_dt): the paper reports 0.95..1.16 on PQ; here 0.98..1.13
    assert 0.95 <= branch["ratio"].min() and branch["ratio"].max() <= 1.16
    # C1 range of the paper (-0.45 < C1 < -0.22), within 0.035
    assert -0.45 - 0.035 < pq["C1"].min() < pq["C1"].max() < -0.22 + 0.035
    # K has an interior minimum at phi ~ pi (here 3.25)
    i = np.argmin(branch["K"])
    assert 0 < i < branch["K"].size - 1 and abs(branch["phi"][i] - np.pi) < 0.25
    # d: U-shaped in C2 ("convex") with an interior minimum at small C2 (here 0.0064)
    o = np.argsort(branch["C2"])
    j = np.argmin(branch["d"][o])
    assert 0 < j < o.size - 1 and branch["C2"][o][j] < 0.01
    assert np.all(np.diff(branch["d"][o][j:]) > 0) and np.all(np.diff(branch["d"][o][: j + 1]) < 0)


def test_post_reading_claims():
    r = lin.along_segment(G, 101, reading="post")
    assert np.all(r["on_branch"]) and np.all(r["C2"] > 0)
    assert np.all((r["phi"] > np.pi / 2) & (r["phi"] < 3 * np.pi / 2))
    assert 0.95 <= r["ratio"].min() and r["ratio"].max() <= 1.16


def test_segment_readings_and_t_inverse_d():
    """The three readings of PQ (segment_pq's docstring): their relations to one another, the paper's
    C1-C2 relation as the literal reading's exact closed form, and which points lie in T^-1(D), by
    the scipy reference integrator."""
    x, d_post = lin.segment_pq(G, 41, reading="post")
    _, d_pre = lin.segment_pq(G, 41, reading="pre")
    t_sw, d_sw = lin.segment_pq(G, 41)
    np.testing.assert_allclose(d_post * np.cos(2 * x), d_pre, rtol=1e-14)
    np.testing.assert_allclose(t_sw, 0.86 * x - 0.037, rtol=1e-14)  # theta1- = 0.86 theta1'+ - 0.037
    np.testing.assert_allclose(d_sw * np.cos(2 * t_sw), x, rtol=1e-14)
    C1, C2 = lin.c1_c2(x, d_pre, G)
    # The literal line y = 0.86 x - 0.037 gives C1 = (1.86 x - 0.048)/2 and C2 = (0.14 x + 0.026)/2
    # exactly, so C1 = (93/7) C2 - 0.024 - 0.93 * 0.013 / 0.07: the closed form, and the paper's
    # rounded C1 = -0.2 + 13.3 C2 to its printed digits.
    slope, intercept = np.polyfit(C2, C1, 1)
    assert slope == pytest.approx(93 / 7, rel=1e-10) and intercept == pytest.approx(
        -0.024 - 0.93 * 0.013 / 0.07
    )
    assert abs(slope - 13.3) < 0.05 and abs(intercept + 0.2) < 0.005
    assert np.all(C2 < 0)

    # Membership of each reading in T^-1(D) (T of the point takes a step) by walker's count_steps, equal
    # to the independent scipy reference's at every other point, and the chords segment_pq's docstring
    # states (measured
    # there on 2001 points): "swapped" entirely inside, "post" inside for -0.354 < theta1- < -0.183,
    # "pre" only for -0.2096 < theta1- < -0.151 (both upper ends lie beyond PQ's -0.199).
    def in_t_inv_d(t, d):
        th, dth = -t, d * np.cos(2 * t)
        mine = walker.count_steps(th, dth, G, 1)[0] >= 1
        ref = [ref_stride(a, b, G)[3] == 0 for a, b in zip(th[::2], dth[::2], strict=True)]  # every other
        np.testing.assert_array_equal(mine[::2], ref)
        return mine

    assert np.all(in_t_inv_d(t_sw, d_sw))
    np.testing.assert_array_equal(in_t_inv_d(x, d_post), x > -0.354)
    np.testing.assert_array_equal(in_t_inv_d(x, d_pre), x > -0.2096)
    with pytest.raises(ValueError):
        lin.segment_pq(0.01)
    with pytest.raises(ValueError):
        lin.segment_pq(G, reading="x")


def test_nonlinear_check_near_the_saddle(pq):
    """nonlinear_check's true steps from the linearized starts near the saddle (small C2) equal the
    independent scipy reference's (tests/reference.py: step time and pre-impact state to 1e-9), and
    the linearization is good there: Delta within 5 %, the end point within 0.04 rad of the PQ point
    (a bound on the linearization, measured on the reference: up to 0.027 rad, near the fold)."""
    i = np.nonzero(pq["on_branch"] & (pq["C2"] < 0.012))[0]
    assert i.size > 10
    chk = lin.nonlinear_check(
        pq["theta1_start"][i],
        pq["dtheta1_start"][i],
        pq["delta"][i],
        pq["theta1_h"][i],
        pq["dtheta1_h"][i],
        G,
    )
    assert np.all(chk["fall"] == 0)
    for k, j in enumerate(i[::3]):
        r = ref_heelstrike(pq["theta1_start"][j], pq["dtheta1_start"][j], G)
        assert r.cause == 0 and abs(r.time - chk["step_time"][3 * k]) < 1e-9
        assert abs(r.state[0] - chk["theta1_end"][3 * k]) < 1e-9
        assert abs(r.state[1] - chk["dtheta1_end"][3 * k]) < 1e-9
    assert np.all(np.abs(chk["delta_error"]) / pq["delta"][i] < 0.05)
    assert np.all(chk["end_error"] < 0.04)
    bad = lin.nonlinear_check([np.nan], [0.1], [1.0], [0.0], [0.0], G)
    assert bad["fall"][0] == -1 and np.isnan(bad["step_time"][0])


def test_no_root_gives_nan():
    s = lin.solve(0.2, 0.3, G, delta_max=0.5)
    assert all(math.isnan(v) for v in s)
    arr = lin.solve(np.array([-0.3, np.nan]), 0.02, G)
    assert np.isfinite(arr.delta[0]) and np.isnan(arr.delta[1])


def test_overflowing_inputs_warn_nothing():
    # |C| near the float limit overflows C exp(Delta) in the scan (found by the fuzz test): no
    # RuntimeWarning; the points whose scan overflows before any root get NaN, as before.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = lin.solve(np.array([1e300, -1e308, 1e200]), np.array([1e300, 1e-3, -1e250]), G)
    assert out.delta.shape == (3,) and np.isnan(out.delta[1:]).all()
