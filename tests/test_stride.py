"""The stride map S and step counting against the independent scipy reference (tests/reference.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import GAMMA, window_sample
from reference import paper_rhs, post_impact, ref_count_steps, ref_heelstrike, ref_stride, ref_stride_many
from scipy.integrate import solve_ivp

import walker
from walker import (
    FALL_BACKWARD,
    FALL_CAUSES,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
)

S_TOL = 1e-9

# Found by a random search (seed 1, 200 000 points, theta1 in (0, 1.5), theta1' in (-4, 0.5),
# gamma = 0.011) for kernel code FALL_CONTACT_AWAY; it lies just above W^cs (slow passage).
CONTACT_AWAY_POINT = (1.28981216, -1.19353044)

# Grazing contact at gamma = 0.011, found by scanning v along u = -0.01 of the rotated window for a
# change of fall code, bisecting it to v = 0.348203368222907 (where max g = 0: the graze vanishes),
# and stepping up to v = 0.3483: (theta1, theta1') = ((u + v)/2, (u - v)/2). There g rises above
# zero with theta1 ~ -0.107 to a peak of ~4.7e-5 and falls back within ~0.034 time units; that
# downward crossing is the heelstrike. Without it the walker falls (hip on the ground at t ~ 5.06).
GRAZE_POINT = (0.16915, -0.17915)


def _dense(theta1, dtheta1, gamma, t_end):
    """Tight dense solution from a point of T(H) (for inspecting g = 2 theta1 - theta2)."""
    return solve_ivp(
        paper_rhs,
        (0.0, t_end),
        post_impact(theta1, dtheta1),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        max_step=0.01,
        args=(gamma,),
        dense_output=True,
    ).sol


def _g(sol, t):
    y = sol(t)
    return 2.0 * y[0] - y[2]


# --- (a) S against the reference ---------------------------------------------------------------


def test_stride_matches_reference(window80):
    """On 80 random points of the rotated window at gamma = 0.011, the kernel and the reference
    give the same fall code everywhere and agree on S (theta1_next, theta1'_next) and the step time
    (or the time of the fall) to 1e-9."""
    th, dth = window80
    k1, k2, kt, kf = walker.stride(th, dth, GAMMA)
    r1, r2, rt, rf = ref_stride_many(th, dth, GAMMA)
    np.testing.assert_array_equal(kf, rf)
    stepped = kf == FALL_NONE
    assert stepped.sum() >= 10 and (~stepped).sum() >= 10  # both kinds of outcome are exercised
    err = max(
        np.abs(k1[stepped] - r1[stepped]).max(),
        np.abs(k2[stepped] - r2[stepped]).max(),
        np.abs(kt - rt).max(),
    )
    print(f"max |S_kernel - S_ref| and |t_kernel - t_ref| over {th.size} points: {err:.2e}")
    assert err < S_TOL
    assert np.all(np.isnan(k1[~stepped])) and np.all(np.isnan(k2[~stepped]))


# --- (b) step counts against the reference ------------------------------------------------------


def _count_agreement(gamma, n, seed):
    th, dth = window_sample(n, seed)
    ks, _, _, kf = walker.count_steps(th, dth, gamma, 12)
    bad = []
    for i in range(n):
        rs, _, _, rf, margin = ref_count_steps(th[i], dth[i], gamma, 12)
        if rs != ks[i] or rf != kf[i]:
            bad.append((float(th[i]), float(dth[i]), int(ks[i]), rs, int(kf[i]), rf, margin))
    return ks, bad


@pytest.mark.parametrize("gamma", [0.011, 0.016, 0.019])
def test_count_steps_matches_reference_small(gamma):
    """On 30 window points per slope, walker.count_steps(n_max=12) and the iterated reference give
    the same step count and fall code, with at most one disagreement, at a point whose orbit passes
    within 1e-6 of a boundary of D (reference margin, see RefStep)."""
    ks, bad = _count_agreement(gamma, 30, 7)
    for b in bad:
        print("disagreement (theta1, theta1', steps k/ref, fall k/ref, margin):", b)
    assert len(bad) <= 1
    assert all(b[-1] < 1e-6 for b in bad)  # only orbits passing next to a boundary of D
    assert len(set(ks.tolist())) >= 2  # the sample is not trivially all-falling


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [0.011, 0.016, 0.019])
def test_count_steps_matches_reference_rate(gamma):
    """On 300 window points per slope, >= 99.5 % of the step counts (n_max = 12) and fall codes are
    identical to the reference; the disagreeing points (printed) have orbits within 1e-6 of a
    boundary of D (reference margin, see RefStep)."""
    n = 300
    ks, bad = _count_agreement(gamma, n, 11)
    rate = 1.0 - len(bad) / n
    print(f"gamma={gamma}: identical step counts {rate:.2%} of {n}; steps histogram {np.bincount(ks)}")
    for b in bad:
        print("  disagreement (theta1, theta1', steps k/ref, fall k/ref, margin):", b)
    assert rate >= 0.995
    assert all(b[-1] < 1e-6 for b in bad)  # only orbits passing next to a boundary of D


@pytest.mark.parametrize("kernel", ["lanes", "scalar"])
def test_count_steps_stops_at_exactly_n_max(kernel):
    """With the cap n_max = 1..4 both kernels count min(k, n_max) steps, k the steps walker.orbit
    takes from the point (its own kernel, 6 strides), and end at orbit point number min(k, n_max):
    a cap that lets one stride more or one fewer fails on every point still walking at the cap."""
    th, dth = window_sample(40, 5)
    walks = 0
    for n_max in (1, 2, 3, 4):
        ks, k_th, k_dth, kf = walker.count_steps(th, dth, GAMMA, n_max, kernel=kernel)
        for i in range(th.size):
            pts = walker.orbit(th[i], dth[i], GAMMA, 6)[0]
            k = min(len(pts) - 1, n_max)
            walks += k == n_max
            assert ks[i] == k and (kf[i] == 0) == (k == n_max)
            np.testing.assert_allclose((k_th[i], k_dth[i]), pts[k], rtol=0, atol=1e-8)
    assert walks >= 10  # enough points are still walking at the cap


# --- (c) fall codes -----------------------------------------------------------------------------


def test_fall_codes_are_the_documented_ones():
    """The cause codes are exactly 0..5, each documented in FALL_CAUSES."""
    codes = [FALL_NONE, FALL_BACKWARD, FALL_HIP_GROUND, FALL_CONTACT_AWAY, FALL_TIMEOUT, FALL_INVALID]
    assert sorted(codes) == list(range(6))
    assert sorted(FALL_CAUSES) == codes and all(FALL_CAUSES[c] for c in codes)


def test_every_fall_code_appears():
    """Each code is produced, by the kernel and the reference alike, for a suitable input."""
    cases = {
        FALL_NONE: (0.2, -0.2, {}),
        FALL_BACKWARD: (0.3, -0.05, {}),
        FALL_HIP_GROUND: (0.2, -0.8, {}),
        FALL_CONTACT_AWAY: (*CONTACT_AWAY_POINT, {}),
        # Just above W^cs: the passage near the saddle takes > 10, longer than the limit.
        FALL_TIMEOUT: (0.3, float(walker.wcs(0.3, GAMMA)) - 1e-6, {"t_max": 8.0}),
        FALL_INVALID: (-0.1, -0.2, {}),
    }
    for code, (a, b, kw) in cases.items():
        k = walker.stride(a, b, GAMMA, **kw)
        r = ref_stride(a, b, GAMMA, **kw)
        assert k[3] == r[3] == code, (code, k, r)
        assert abs(k[2] - r[2]) < S_TOL
    k = walker.stride(*CONTACT_AWAY_POINT, GAMMA)
    assert k[2] > 5.0  # the hip reached the ground after a long slow passage


def test_fall_codes_exhaustive_on_a_broad_sample():
    """On 5 000 points of a region much wider than the figure windows (including theta1 <= 0 and
    theta1' > 0), every code returned is one of FALL_CAUSES, and the next point is finite exactly
    where the walker stepped."""
    rng = np.random.default_rng(5)
    th = rng.uniform(-0.2, 1.5, 5000)
    dth = rng.uniform(-4.0, 1.0, 5000)
    a, b, t, f = walker.stride(th, dth, GAMMA, t_max=20.0)
    assert set(np.unique(f).tolist()) <= set(FALL_CAUSES)
    assert f.dtype == np.int8
    np.testing.assert_array_equal(np.isfinite(a), f == FALL_NONE)
    np.testing.assert_array_equal(np.isfinite(b), f == FALL_NONE)
    assert np.all(f[th <= 0.0] == FALL_INVALID)
    assert np.all((t >= 0.0) & (t <= 20.0))


def test_backward_fall_is_decided_at_t0():
    """Below W^cs (stance energy below the saddle's, theta1 > gamma) the fall is backward with step
    time 0 and NaN state, without integrating; also theta1' > 0 on the far side."""
    th = np.array([0.3, 0.5, 0.9, 0.3])
    dth = np.array([walker.wcs(0.3, GAMMA) + 1e-9, -0.1, -0.5, 0.1])
    a, b, t, f = walker.stride(th, dth, GAMMA)
    assert np.all(f == FALL_BACKWARD) and np.all(t == 0.0)
    assert np.all(np.isnan(a)) and np.all(np.isnan(b))
    state, t, f = walker.heelstrike(th, dth, GAMMA)
    assert np.all(np.isnan(state)) and np.all(t == 0.0) and np.all(f == FALL_BACKWARD)


@pytest.mark.parametrize("theta1", [0.0, -0.0, -1e-300, -0.1])
def test_theta1_not_positive_is_invalid(theta1):
    """A start with theta1 <= 0 is not a post-impact state: FALL_INVALID at t = 0, no steps."""
    assert walker.stride(theta1, -0.2, GAMMA)[2:] == (0.0, FALL_INVALID)
    assert walker.count_steps(np.array([theta1]), np.array([-0.2]), GAMMA, 5)[0][0] == 0
    assert walker.count_steps(np.array([theta1]), np.array([-0.2]), GAMMA, 5)[3][0] == FALL_INVALID


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_raises(bad):
    """NaN or inf in either coordinate raises ValueError in every driver."""
    for args in [(bad, -0.2), (0.2, bad), (np.array([0.2, bad]), np.array([-0.2, -0.2]))]:
        with pytest.raises(ValueError):
            walker.stride(*args, GAMMA)
        with pytest.raises(ValueError):
            walker.heelstrike(*args, GAMMA)
        with pytest.raises(ValueError):
            walker.count_steps(*args, GAMMA, 3)
        with pytest.raises(ValueError):
            walker.count_steps_serial(*args, GAMMA, 3)
    with pytest.raises(ValueError):
        walker.orbit(bad, -0.2, GAMMA, 3)


BROADCAST = [(np.full(3, 0.2), -0.2), (0.2, np.full((2, 3), -0.2)), (np.full((2, 1), 0.2), np.full(3, -0.2))]


@pytest.mark.parametrize("th, dth", BROADCAST)
def test_broadcast_inputs_reach_the_kernels_as_plain_arrays(th, dth):
    """What the drivers hand to numba is not a view of np.broadcast_arrays: numpy flags those
    "warn on write", and reading the flag (as numba's typeof does) raises its FutureWarning."""
    import warnings

    from walker.stride import _check_points

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a, b = _check_points(th, dth)
        assert a.flags.writeable and b.flags.writeable
    assert a.shape == b.shape == np.broadcast_shapes(np.shape(th), np.shape(dth))
    assert np.all(a == 0.2) and np.all(b == -0.2)
    with pytest.raises(ValueError):
        _check_points(np.zeros(2), np.zeros(3))


@pytest.mark.parametrize("gamma", [0.0, -0.01, 0.1, 0.2, math.nan, math.inf])
def test_gamma_outside_range_raises(gamma):
    """A slope outside (0, 0.1) raises ValueError."""
    with pytest.raises(ValueError):
        walker.stride(0.2, -0.2, gamma)
    with pytest.raises(ValueError):
        walker.count_steps(np.array([0.2]), np.array([-0.2]), gamma, 3)
    with pytest.raises(ValueError):
        walker.orbit(0.2, -0.2, gamma, 3)


# --- (d) the t = 0 point and scuffing -----------------------------------------------------------


def test_start_on_contact_surface_is_not_a_heelstrike():
    """Every start is on 2 theta1 - theta2 = 0 (with 2 theta1' - theta2' < 0). With theta1 just
    above 0 the stance leg passes theta1 = 0 within ~1e-9 while g is still ~0: a detector that
    forgets the t = 0 point would report a heelstrike there. The kernel's step equals the
    reference's, a full step later."""
    for th1 in (1e-9, 1e-6, 0.02):
        k = walker.stride(th1, -0.2, GAMMA)
        r = ref_stride(th1, -0.2, GAMMA)
        assert k[3] == r[3]
        assert k[2] > 1.0 and abs(k[2] - r[2]) < S_TOL
        if k[3] == FALL_NONE:
            assert abs(k[0] - r[0]) < S_TOL and abs(k[1] - r[1]) < S_TOL


def test_scuffing_near_mid_stance_is_ignored(window80):
    """The swing foot passes through the slope (g = 2 theta1 - theta2 changes sign, upward) while
    theta1 >= 0 on many window orbits. That scuff is ignored: on orbits that step, the kernel
    reports the later admissible heelstrike (theta1 < 0, g = 0, 2 theta1' - theta2' < 0) at the
    reference's time. (Orbits that fall forward in the window never scuff; that the scuff is not
    taken for the foot touching the slope moving away is shown by the fall codes of
    test_stride_matches_reference.)"""
    th, dth = window80
    state, t, f = walker.heelstrike(th, dth, GAMMA)
    scuffed = 0
    for i in np.nonzero(f == FALL_NONE)[0]:
        sol = _dense(th[i], dth[i], GAMMA, t[i])
        ts = np.linspace(1e-3, t[i] - 1e-3, 2000)
        ys = sol(ts)
        gs = 2.0 * ys[0] - ys[2]
        change = np.nonzero(np.diff(np.sign(gs)) != 0)[0]
        if np.any(ys[0, change] >= 0.0):
            scuffed += 1
            r = ref_heelstrike(th[i], dth[i], GAMMA)
            assert r.cause == FALL_NONE and abs(t[i] - r.time) < S_TOL
        s = state[i]
        assert s[0] < 0.0 and abs(2.0 * s[0] - s[2]) < 1e-12 and 2.0 * s[1] - s[3] < 0.0
    print("stepping orbits with a scuff at theta1 >= 0:", scuffed)
    assert scuffed >= 5  # the situation is common in the window, so the test is not vacuous


# --- (e) grazing contact ------------------------------------------------------------------------


def test_grazing_contact_is_found():
    """At GRAZE_POINT the heelstrike function rises just above zero (peak < 1e-4) with theta1 < 0
    and falls back within a few hundredths: the kernel finds that downward crossing as the tight
    reference does, while a naive check of the sign of g every 0.2 time units misses it."""
    a, b = GRAZE_POINT
    k = walker.stride(a, b, GAMMA)
    r = ref_stride(a, b, GAMMA)
    assert k[3] == r[3] == FALL_NONE
    assert abs(k[2] - r[2]) < S_TOL and abs(k[0] - r[0]) < S_TOL and abs(k[1] - r[1]) < S_TOL
    sol = _dense(a, b, GAMMA, 6.0)
    # The graze: the positive part of g around the heelstrike is short and shallow.
    ts = np.linspace(k[2] - 0.2, k[2], 20001)
    gs = _g(sol, ts)
    pos = ts[gs > 0.0]
    assert 0.0 < gs.max() < 1e-4
    assert 0.005 < pos[-1] - pos[0] < 0.05
    assert sol(pos[0])[0] < 0.0
    # Naive detection: sign of g only at coarse sample times.
    tc = np.arange(0.0, 6.0, 0.2)
    yc = sol(tc)
    gc = 2.0 * yc[0] - yc[2]
    naive = [tc[j] for j in range(1, tc.size) if yc[0, j] < 0.0 and gc[j - 1] > 0.0 and gc[j] <= 0.0]
    assert naive == []
    # It sees g < 0 at every sample with theta1 < 0, so it would report a fall (the hip reaching
    # the ground at t ~ 5.06) instead of the step.
    assert np.all(gc[(yc[0] < 0.0)] < 0.0)


# The same graze, bisected closer to where it vanishes: v = 0.3482036 on u = -0.01, peak of g ~1.1e-7,
# positive for ~7e-4 time units, far shorter than one integrator step.
TINY_GRAZE_POINT = (0.1691018, -0.1791018)


def test_tiny_graze_kernel_and_reference_agree_scipy_events_miss_it():
    """At TINY_GRAZE_POINT the kernel and the reference (which brackets g between the zeros of g')
    both find the heelstrike at the graze, agreeing to 1e-8 (the crossing is ill-conditioned: g'
    there is only ~5e-4, so the reference's ~1e-12 error in g moves it by ~2e-9); scipy's own event
    search (direction=-1, max_step=0.01, rtol=1e-12) compares signs at step ends only and misses it,
    reporting no admissible contact before the hip reaches the ground."""
    a, b = TINY_GRAZE_POINT
    k = walker.stride(a, b, GAMMA)
    r = ref_heelstrike(a, b, GAMMA)
    assert k[3] == r.cause == FALL_NONE
    assert abs(k[2] - r.time) < 1e-8
    assert abs(2.0 * r.state[1] - r.state[3]) < 1e-3  # nearly tangential: a graze

    def contact(t, s, gamma):
        return 2.0 * s[0] - s[2]

    def hip(t, s, gamma):
        return s[0] + 0.5 * math.pi

    contact.direction = -1
    hip.terminal = True
    hip.direction = -1
    sol = solve_ivp(
        paper_rhs,
        (0.0, 60.0),
        post_impact(a, b),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        max_step=0.01,
        args=(GAMMA,),
        events=[contact, hip],
    )
    admissible = [t for t, y in zip(sol.t_events[0], sol.y_events[0], strict=True) if y[0] < 0.0]
    assert admissible == [] and sol.t_events[1].size == 1


def test_graze_boundary_located_like_reference():
    """Where the graze vanishes (u = -0.01, v between 0.3482 and 0.3483: falls forward below, steps
    above) the kernel's boundary, bisected to 1e-15 in v, is where the reference's peak of g is
    zero to 1e-9 (reference margin), and 1e-6 to either side the two agree on the fall code: the
    boundary of D is placed consistently, so step-count disagreements need orbits this close."""
    u = -0.01

    def code(v):
        return walker.stride(*map(float, walker.from_rotated(u, v)), GAMMA)[3]

    lo, hi = 0.3482, 0.3483
    assert (code(lo), code(hi)) == (FALL_HIP_GROUND, FALL_NONE)
    while hi - lo > 1e-15:
        mid = 0.5 * (lo + hi)
        if code(mid) == FALL_HIP_GROUND:
            lo = mid
        else:
            hi = mid
    for v in (lo, hi):
        assert ref_heelstrike(*map(float, walker.from_rotated(u, v)), GAMMA).margin < 1e-9
    for v, expected in ((lo - 1e-6, FALL_HIP_GROUND), (hi + 1e-6, FALL_NONE)):
        th1, dth1 = map(float, walker.from_rotated(u, v))
        assert code(v) == ref_heelstrike(th1, dth1, GAMMA).cause == expected


# --- (f) slow passages near the saddle ----------------------------------------------------------


def test_slow_passage_step_time_grows_like_log():
    """For starts at distance delta above W^cs the step time grows like -ln(delta): the slope of
    step time (or time of the fall) against ln(1/delta) over delta in [1e-12, 1e-3] is ~1 (the
    saddle's unstable eigenvalue); the swing-leg phase at exit adds a bounded scatter."""
    deltas = np.logspace(-3, -12, 19)
    th = np.full(deltas.size, 0.3)
    dth = walker.wcs(th, GAMMA) - deltas
    _, _, t, f = walker.stride(th, dth, GAMMA, t_max=100.0)
    assert np.all((f == FALL_NONE) | (f == FALL_HIP_GROUND) | (f == FALL_CONTACT_AWAY))
    slope = np.polyfit(np.log(1.0 / deltas), t, 1)[0]
    print(f"d(step time)/d ln(1/delta) = {slope:.3f}")
    assert 0.7 < slope < 1.3


@pytest.mark.parametrize("delta", [1e-5, 1e-6, 1e-7])
def test_slow_passage_matches_reference_and_times_out(delta):
    """Near W^cs (step time > 10) kernel and the tightest reference (rtol = atol = 3e-14) agree on
    the fall code and on S to 5e-14/delta, and t_max = 8 turns the step into FALL_TIMEOUT at t = 8.

    Why the tolerance scales with 1/delta: the orbit leaves the saddle at a time set by its distance
    delta to W^s, so an energy error e of the integration moves the exit by ~e/delta. The reference's
    energy drift (~1.5e-13 at rtol 1e-12, ~4e-15 at 3e-14) dominates; the kernel keeps E to 1e-15."""
    th1 = 0.3
    dth1 = float(walker.wcs(th1, GAMMA)) - delta
    state, kt_, kf_ = walker.heelstrike(th1, dth1, GAMMA)
    e0 = 0.5 * dth1**2 + math.cos(th1 - GAMMA)
    assert abs(0.5 * state[1] ** 2 + math.cos(state[0] - GAMMA) - e0) < 1e-15
    k = walker.stride(th1, dth1, GAMMA)
    r = ref_stride(th1, dth1, GAMMA, rtol=3e-14, atol=3e-14)
    assert k[2] > 10.0
    assert k[3] == r[3]
    tol = max(S_TOL, 5e-14 / delta)
    print(f"delta={delta:.0e}: step time {k[2]:.4f}, |dt| = {abs(k[2] - r[2]):.1e} (tol {tol:.0e})")
    assert abs(k[2] - r[2]) < tol
    if k[3] == FALL_NONE:
        assert abs(k[0] - r[0]) < tol and abs(k[1] - r[1]) < tol
    kt = walker.stride(th1, dth1, GAMMA, t_max=8.0)
    assert kt[3] == FALL_TIMEOUT and kt[2] == 8.0
    assert ref_stride(th1, dth1, GAMMA, t_max=8.0)[3] == FALL_TIMEOUT


@pytest.mark.parametrize(
    "call",
    [
        lambda: walker.stride(0.3, -0.3, None),
        lambda: walker.stride(0.3, -0.3, True),
        lambda: walker.count_steps(0.2, -0.2, 0.011, True),
        lambda: walker.stride(0.2 + 1j, -0.2, 0.011),
        lambda: walker.count_steps(np.array(["a"]), -0.2, 0.011, 3),
        lambda: walker.orbit(0.2, -0.2, 0.011, -1),
        lambda: walker.capture_radius(np.eye(2) * 0.5, -1.0),
    ],
)
def test_wrong_types_raise_value_error(call):
    """Wrong types (None or bool slopes, bool counts, complex or text points, negative lengths or
    scales) are rejected with ValueError, never a TypeError or a silent conversion."""
    with pytest.raises(ValueError):
        call()
