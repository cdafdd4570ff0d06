"""The paper's linearized U^-1 (walker.linearized): the reduction, the root choice and the claims on PQ."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import walker
from walker import linearized as lin

G = lin.PQ_GAMMA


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
    s = lin.solve(C1, C2, G)
    if not math.isfinite(s.delta):
        return
    assert np.max(np.abs(lin.residuals(C1, C2, G, s))) < 1e-10
    assert s.theta1_start > 0 and 0 < s.delta <= lin.DELTA_MAX and s.K >= 0
    assert abs(s.phi - s.delta) < math.pi / 2  # a > 0 when theta1(-Delta) > 0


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
    # the singularity: the branch starts at C2 ~ 0.004 (paper: 0.0038 < C2), not at 0, though PQ
    # itself reaches C2 ~ 0 (E^cu)
    assert pq["C2"].min() < 0.001 and 0.0036 < branch["C2"].min() < 0.006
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
    x, d_post = lin.segment_pq(G, 41, reading="post")
    _, d_pre = lin.segment_pq(G, 41, reading="pre")
    t_sw, d_sw = lin.segment_pq(G, 41)
    np.testing.assert_allclose(d_post * np.cos(2 * x), d_pre, rtol=1e-14)
    np.testing.assert_allclose(t_sw, 0.86 * x - 0.037, rtol=1e-14)  # theta1- = 0.86 theta1'+ - 0.037
    np.testing.assert_allclose(d_sw * np.cos(2 * t_sw), x, rtol=1e-14)
    C1, C2 = lin.c1_c2(x, d_pre, G)
    np.testing.assert_allclose(np.polyfit(C2, C1, 1), [13.29, -0.1967], atol=0.01)  # the paper's relation
    assert np.all(C2 < 0)

    def in_t_inv_d(t, d):
        return walker.count_steps(-t, d * np.cos(2 * t), G, 1)[0] >= 1

    assert np.all(in_t_inv_d(t_sw, d_sw))
    inner = slice(4, 37)  # theta1 in about (-0.348, -0.215): well inside the chord (-0.354, -0.183)
    assert np.all(in_t_inv_d(x, d_post)[inner])
    assert not np.any(in_t_inv_d(x, d_pre)[:30])
    with pytest.raises(ValueError):
        lin.segment_pq(0.01)
    with pytest.raises(ValueError):
        lin.segment_pq(G, reading="x")


def test_nonlinear_check_near_the_saddle(pq):
    # the linearization is good where the orbit stays near the saddle (small C2): report-level bounds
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
    assert np.all(np.abs(chk["delta_error"]) / pq["delta"][i] < 0.05)
    assert np.all(chk["end_error"] < 0.04)  # up to 0.027 rad, largest near the fold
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
