"""The controlled walker (``walker.models.controlled``: hip spring k, push-off P, feedback gain kappa)
against an independent scipy reference written here, and its special cases.

The reference (``ref_step``) integrates the swing equations in the paper's form (eq. 2) plus the
spring term, with ``solve_ivp`` DOP853 at rtol = atol = 1e-12, in two phases as tests/reference.py
does: from T(H) until the stance leg passes the slope normal (``theta1 = 0``; no heelstrike is
admissible before, ``theta1 < 0`` being required), then with ``max_step`` bounded until the first
downward zero of ``g = 2 theta1 - theta2`` (terminal event, direction -1: ``g' = 2 theta1' - theta2'
< 0`` there) or the hip reaching the ground (``theta1 = -pi/2``, a fall). The jump with the push-off
is written again from Kuo (2002). Nothing in the reference calls walker's kernels, right-hand side,
jump or feedback: its feedback target E* comes from its own fixed point (Newton on the reference map
without feedback).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import walker
from walker.feedback import find_gait
from walker.models import build, controlled, simplest
from walker.paper import GAMMA_MAIN, ROTATED_WINDOW

RTOL = ATOL = 1e-12
MAX_STEP = 0.01
T_MAX = 60.0

# (gamma, k, P) where the tests compare strides; gamma = 0 is level ground (walking needs P > 0).
CASES = [(0.011, 0.5, 0.0), (0.011, 0.0, 0.02), (0.019, 1.0, 0.01), (0.0, 0.0, 0.08), (0.0, 1.0, 0.1)]
# (gamma, k, P) with a period-1 gait find_gait finds (checked below); for fixed points and multipliers.
GAITS = [(0.011, 0.5, 0.0), (0.019, 1.0, 0.01), (0.0, 1.0, 0.1), (0.011, 0.0, 0.0)]


# ----------------------------------------------------------------------------------------------------
# The independent reference
# ----------------------------------------------------------------------------------------------------


def ctrl_rhs(t, s, gamma, k):
    """Paper eq. (2) solved for the accelerations, plus the hip spring's torque ``-k theta2``:
    ``theta1'' = sin(theta1 - gamma)``,
    ``theta2'' = (1 - cos theta2) theta1'' + theta1'^2 sin theta2 - sin(theta2 - theta1 + gamma) - k theta2``
    (the same as ``sin(theta1 - gamma) + (theta1'^2 - cos(theta1 - gamma)) sin theta2 - k theta2``)."""
    th1, d1, th2, d2 = s
    dd1 = math.sin(th1 - gamma)
    dd2 = (1.0 - math.cos(th2)) * dd1 + d1 * d1 * math.sin(th2) - math.sin(th2 - th1 + gamma) - k * th2
    return [d1, dd1, d2, dd2]


def energy(theta1, dtheta1, gamma):
    """Stance energy ``theta1'^2 / 2 + cos(theta1 - gamma)``."""
    return 0.5 * dtheta1**2 + math.cos(theta1 - gamma)


def kuo_jump(theta1, dtheta1, push):
    """Post-impact ``(theta1+, theta1'+)`` of the pre-impact ``(theta1-, theta1'-)`` with a push-off
    impulse ``push`` along the trailing leg (Kuo 2002)."""
    return -theta1, math.cos(2.0 * theta1) * dtheta1 + push * math.sin(2.0 * theta1)


def _events():
    def mid(t, s, *a):
        return s[0]

    mid.terminal, mid.direction = True, -1

    def turn(t, s, *a):  # the stance leg turning back: a backward fall
        return s[1]

    turn.terminal, turn.direction = True, 1

    def contact(t, s, *a):
        return 2.0 * s[0] - s[2]

    contact.terminal, contact.direction = True, -1

    def hip(t, s, *a):
        return s[0] + 0.5 * math.pi

    hip.terminal, hip.direction = True, -1
    return [mid, turn], [contact, hip]


PHASE1, PHASE2 = _events()


def ref_heelstrike(theta1, dtheta1, gamma, k):
    """``(pre-impact state (4,), step time, ok)`` from the point ``(theta1, theta1')`` of T(H)."""
    s0 = [theta1, dtheta1, 2.0 * theta1, (1.0 - math.cos(2.0 * theta1)) * dtheta1]
    kw = dict(method="DOP853", rtol=RTOL, atol=ATOL, args=(gamma, k))
    r1 = solve_ivp(ctrl_rhs, (0.0, T_MAX), s0, events=PHASE1, **kw)
    if not r1.t_events[0].size:
        return None, r1.t[-1], False
    t1 = float(r1.t_events[0][0])
    r2 = solve_ivp(ctrl_rhs, (0.0, T_MAX), r1.y_events[0][0], events=PHASE2, max_step=MAX_STEP, **kw)
    if not r2.t_events[0].size:
        return None, t1 + r2.t[-1], False
    return np.array(r2.y_events[0][0]), t1 + float(r2.t_events[0][0]), True


def ref_stride(theta1, dtheta1, gamma, k, P, kappa=0.0, e_target=0.0):
    """The reference S: ``(theta1+, theta1'+, step time)``; None where the walker falls."""
    pre, t, ok = ref_heelstrike(theta1, dtheta1, gamma, k)
    if not ok:
        return None
    push = P if kappa == 0.0 else max(0.0, P + kappa * (e_target - energy(pre[0], pre[1], gamma)))
    return (*kuo_jump(pre[0], pre[1], push), t)


def ref_map(z, *args):
    r = ref_stride(float(z[0]), float(z[1]), *args)
    assert r is not None
    return np.array(r[:2])


def ref_jacobian(z, *args, h=2e-4):
    """Central differences of the reference map, Richardson-extrapolated (h, h/2): O(h^4)."""

    def d(h):
        cols = [(ref_map(z + e, *args) - ref_map(z - e, *args)) / (2 * h) for e in np.eye(2) * h]
        return np.column_stack(cols)

    return (4.0 * d(h / 2) - d(h)) / 3.0


def ref_fixed_point(z, *args, iters=8):
    """Newton on ``S(z) - z`` of the reference map from ``z``."""
    z = np.array(z, dtype=float)
    for _ in range(iters):
        f = ref_map(z, *args) - z
        if np.max(np.abs(f)) < 1e-13:
            break
        h = 1e-6
        jac = np.column_stack(
            [(ref_map(z + e, *args) - ref_map(z - e, *args)) / (2 * h) for e in np.eye(2) * h]
        )
        z = z - np.linalg.solve(jac - np.eye(2), f)
    return z


def ref_energy_target(gamma, k, P, z0):
    """E* by the reference: the pre-impact stance energy on its own period-1 gait without feedback."""
    z = ref_fixed_point(z0, gamma, k, P)
    pre, _, ok = ref_heelstrike(z[0], z[1], gamma, k)
    assert ok
    return energy(pre[0], pre[1], gamma), z


def fd_jacobian(z, gamma, model, h=1e-5):
    """Central differences of ``walker.stride``, Richardson-extrapolated (h, h/2)."""

    def d(h):
        cols = []
        for e in np.eye(2) * h:
            p = walker.stride(z[0] + e[0], z[1] + e[1], gamma, model=model)
            m = walker.stride(z[0] - e[0], z[1] - e[1], gamma, model=model)
            assert p[3] == 0 and m[3] == 0
            cols.append((np.array(p[:2]) - np.array(m[:2])) / (2 * h))
        return np.column_stack(cols)

    return (4.0 * d(h / 2) - d(h)) / 3.0


def sorted_eigs(j):
    ev = np.linalg.eigvals(j)
    return ev[np.lexsort((ev.imag, ev.real))]


@pytest.fixture(scope="module")
def gaits():
    """The period-1 gaits of GAITS (find_gait) by (gamma, k, P)."""
    out = {}
    for g, k, P in GAITS:
        z = find_gait(g, controlled(hip_stiffness=k, push_off=P).kernel_params())
        assert z is not None, (g, k, P)
        out[(g, k, P)] = np.array(z)
    return out


# ----------------------------------------------------------------------------------------------------
# Strides against the reference
# ----------------------------------------------------------------------------------------------------


def _starts(gamma, k, P):
    """Three starts that take a step: near the gait where find_gait has one; else (no stable gait:
    the walker falls within a few steps) three stepping points of a coarse grid of T(H)."""
    m = controlled(hip_stiffness=k, push_off=P)
    z = find_gait(gamma, m.kernel_params())
    if z is not None:
        return [z, z + [0.01, -0.005], z + [-0.008, 0.01]]
    th, dth = np.meshgrid(np.linspace(0.1, 0.4, 7), np.linspace(-0.5, -0.1, 9))
    ok = walker.stride(th, dth, gamma, model=m)[3] == walker.FALL_NONE
    pts = np.stack([th[ok], dth[ok]], axis=-1)
    assert len(pts) >= 3
    return list(pts[np.linspace(0, len(pts) - 1, 3).astype(int)])


@pytest.mark.parametrize("gamma,k,P", CASES)
def test_stride_and_step_time_match_the_reference(gamma, k, P):
    m = controlled(hip_stiffness=k, push_off=P)
    for z in _starts(gamma, k, P):
        th, dth, t, fall = walker.stride(z[0], z[1], gamma, model=m)
        ref = ref_stride(z[0], z[1], gamma, k, P)
        assert fall == walker.FALL_NONE and ref is not None, (z, fall)
        np.testing.assert_allclose([th, dth, t], ref, rtol=0, atol=1e-9)
        pre, t2, f2 = walker.heelstrike(z[0], z[1], gamma, model=m)
        pre_ref, t_ref, _ = ref_heelstrike(z[0], z[1], gamma, k)
        assert int(f2) == 0 and float(t2) == t
        np.testing.assert_allclose(pre, pre_ref, rtol=0, atol=1e-9)


def test_feedback_stride_off_the_gait_matches_the_reference(gaits):
    """With kappa > 0, off the gait: the push-off P + kappa (E* - E_n), E* from the reference's own
    gait, against walker's (E* from walker.feedback)."""
    gamma, k, P, kappa = 0.019, 1.0, 0.01, 2.0
    e_ref, _ = ref_energy_target(gamma, k, P, gaits[(gamma, k, P)])
    m = controlled(hip_stiffness=k, push_off=P, push_off_gain=kappa)
    for dz in ([0.01, -0.005], [-0.008, 0.01], [0.0, 0.02]):
        z = gaits[(gamma, k, P)] + dz
        got = walker.stride(z[0], z[1], gamma, model=m)
        ref = ref_stride(z[0], z[1], gamma, k, P, kappa, e_ref)
        assert got[3] == 0
        np.testing.assert_allclose(got[:3], ref, rtol=0, atol=1e-9)
        # and the feedback did change the stride (its push-off differs from P there)
        plain = walker.stride(z[0], z[1], gamma, model=m.without_feedback())
        assert abs(plain[1] - got[1]) > 1e-5


# ----------------------------------------------------------------------------------------------------
# Fixed points and multipliers
# ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("key", GAITS[:3])
def test_fixed_point_and_multipliers_match_the_reference(gaits, key):
    gamma, k, P = key
    m = controlled(hip_stiffness=k, push_off=P)
    z = gaits[key]
    th, dth, _, fall, jac = walker.stride_jacobian(z[0], z[1], gamma, model=m)
    assert fall == 0
    np.testing.assert_allclose([th, dth], z, rtol=0, atol=1e-12)  # find_gait's Newton tolerance
    z_ref = ref_fixed_point(z, gamma, k, P)
    np.testing.assert_allclose(z_ref, z, rtol=0, atol=1e-10)
    j_ref = ref_jacobian(z_ref, gamma, k, P)
    np.testing.assert_allclose(jac, j_ref, rtol=0, atol=1e-7)
    np.testing.assert_allclose(sorted_eigs(jac), sorted_eigs(j_ref), rtol=0, atol=1e-7)


def test_level_ground_gait_satisfies_the_push_off_invariant(gaits):
    """On level ground (gamma = 0) the stance energy ``theta1'^2/2 + cos theta1`` is conserved and
    ``cos`` is even, so from the post-impact ``(-a, w)`` to the pre-impact ``(a, v)`` of a period-1
    gait (``a = theta1- < 0``, ``theta1'`` < 0 throughout a forward step) ``|w| = |v|``, i.e. ``w = v``.
    The jump then reads ``v = cos(2a) v + P sin(2a)``: ``v (1 - cos 2a) = P sin 2a``, so

        P = theta1'- tan(theta1-) = |theta1'-| tan|theta1-|     (pre-impact state, both factors < 0)

    (the module docstring's ``P = |theta1'| tan theta1`` with theta1 read as the post-impact angle
    ``theta1+ = -theta1- > 0``). Checked on walker's gait with the pre-impact state from
    walker.heelstrike, and on a second level-ground gait with another push-off and no spring."""
    for k, P in ((1.0, 0.1), (0.0, 0.04)):
        m = controlled(hip_stiffness=k, push_off=P)
        z = gaits[(0.0, k, P)] if (0.0, k, P) in gaits else find_gait(0.0, m.kernel_params())
        assert z is not None, (k, P)
        pre, _, fall = walker.heelstrike(z[0], z[1], 0.0, model=m)
        assert int(fall) == 0
        a, v = pre[0], pre[1]
        assert a < 0 and v < 0
        assert abs(v * math.tan(a) - P) < 1e-11, (k, P, v * math.tan(a))
        assert abs(abs(v) * math.tan(abs(a)) - P) < 1e-11
        assert abs(a + z[0]) < 1e-12 and abs(v - z[1]) < 1e-11  # pre-impact (a, v), post-impact (-a, v)


# ----------------------------------------------------------------------------------------------------
# Feedback
# ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key,kappa", [((0.011, 0.5, 0.0), 1.0), ((0.019, 1.0, 0.01), 2.0), ((0.0, 1.0, 0.1), 5.0)]
)
def test_feedback_keeps_the_gait_and_changes_its_multipliers(gaits, key, kappa):
    """The gait of (gamma, k, P) without feedback is a fixed point with feedback (there E_n = E*,
    P_n = P), and kappa > 0 changes its multipliers (stride_jacobian against central differences of
    walker.stride with the same model). P = 0 is left out on purpose when kappa > 0: the push-off
    ``max(0, kappa (E* - E_n))`` has a kink at the gait, where the map is not differentiable."""
    gamma, k, P = key
    base = controlled(hip_stiffness=k, push_off=P)
    fb = controlled(hip_stiffness=k, push_off=P, push_off_gain=kappa)
    z = gaits[key]
    th, dth, _, fall, jac = walker.stride_jacobian(z[0], z[1], gamma, model=fb)
    assert fall == 0
    np.testing.assert_allclose([th, dth], z, rtol=0, atol=1e-12)
    if P == 0.0:
        return  # the fixed point holds; the multipliers are not defined (kink)
    np.testing.assert_allclose(jac, fd_jacobian(z, gamma, fb), rtol=0, atol=1e-7)
    jac0 = walker.stride_jacobian(z[0], z[1], gamma, model=base)[-1]
    np.testing.assert_allclose(jac0, fd_jacobian(z, gamma, base), rtol=0, atol=1e-7)
    ev, ev0 = sorted_eigs(jac), sorted_eigs(jac0)
    assert np.max(np.abs(ev - ev0)) > 1e-2, (ev, ev0)
    # the feedback term of the jump's Jacobian: d theta1'+ / d(theta1-, theta1'-) gains
    # -kappa sin(2 theta1-) dE/d(theta1-, theta1'-); the determinant of the map changes accordingly
    assert abs(np.linalg.det(jac) - np.linalg.det(jac0)) > 1e-3


# A stable period-1 gait of (gamma, k, P) = (0.011, 0, 0.02) that find_gait misses (reference Newton
# from (0.35, -0.35); multipliers -0.4755 +- 0.3307i, modulus 0.579). It coexists with a walk of
# period about 3 (not settled after 300 steps) through about (0.221, -0.225), (0.240, -0.243),
# (0.256, -0.252), where find_gait's one walking start of its 24 x 24 grid ends.
MISSED = (0.011, 0.0, 0.02)
MISSED_GAIT = np.array([0.24253567, -0.24158222])


def test_missed_gait_is_a_stable_fixed_point_of_walker_and_reference():
    gamma, k, P = MISSED
    z = ref_fixed_point(MISSED_GAIT, gamma, k, P)
    m = controlled(hip_stiffness=k, push_off=P)
    th, dth, _, fall, jac = walker.stride_jacobian(z[0], z[1], gamma, model=m)
    assert fall == 0
    np.testing.assert_allclose([th, dth], z, rtol=0, atol=1e-10)
    assert np.max(np.abs(np.linalg.eigvals(jac))) < 0.6
    steps = walker.count_steps(z[0] + np.array([-1e-3, 0.0, 1e-3]), np.full(3, z[1]), gamma, 300, model=m)[0]
    assert np.all(steps == 300)


def test_find_gait_finds_the_stable_gait_of_k0_p002():
    gamma, k, P = MISSED
    z = find_gait(gamma, controlled(hip_stiffness=k, push_off=P).kernel_params())
    assert z is not None
    np.testing.assert_allclose(z, MISSED_GAIT, atol=1e-7)


def test_lanes_and_scalar_agree_with_feedback_and_count_steps_iterates_stride():
    m = controlled(hip_stiffness=1.0, push_off=0.02, push_off_gain=2.0)
    th, dth = np.meshgrid(np.linspace(0.1, 0.4, 16), np.linspace(-0.5, -0.1, 16))
    a = walker.count_steps(th, dth, 0.011, 30, kernel="lanes", model=m)
    b = walker.count_steps(th, dth, 0.011, 30, kernel="scalar", model=m)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y, equal_nan=True)
    assert np.sum(a[0] == 30) > 5
    x, y, n, alive = th.copy(), dth.copy(), np.zeros(th.shape, int), np.ones(th.shape, bool)
    for _ in range(30):
        r = walker.stride(x, y, 0.011, model=m)
        alive &= r[3] == 0
        n += alive
        x, y = np.where(alive, r[0], x), np.where(alive, r[1], y)
    assert np.array_equal(n, a[0])
    assert np.array_equal(x[alive], a[1][alive]) and np.array_equal(y[alive], a[2][alive])


# ----------------------------------------------------------------------------------------------------
# k = P = kappa = 0 is the paper's model, bit for bit
# ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kernel", ["lanes", "scalar"])
def test_passive_controlled_is_the_paper_model_bit_for_bit(kernel):
    (u_lo, u_hi), (v_lo, v_hi) = ROTATED_WINDOW  # the paper's figure window: basin and boundary
    th, dth = walker.from_rotated(*np.meshgrid(np.linspace(u_lo, u_hi, 24), np.linspace(v_lo, v_hi, 24)))
    gamma = GAMMA_MAIN
    want = walker.count_steps(th, dth, gamma, 25, kernel=kernel, model=None)
    for m in (controlled(), controlled(0.0, 0.0, 0.0), simplest()):
        got = walker.count_steps(th, dth, gamma, 25, kernel=kernel, model=m)
        for a, b in zip(want, got, strict=True):
            assert np.array_equal(a, b, equal_nan=True), m.label()
    assert np.sum(want[0] == 25) > 10  # the grid holds walking starts
    s_want = walker.stride(th, dth, gamma)
    s_got = walker.stride(th, dth, gamma, model=controlled())
    for a, b in zip(s_want, s_got, strict=True):
        assert np.array_equal(a, b, equal_nan=True)
    n_want = walker.noisy_count_steps(th, dth, gamma, 0.001, 25, seed=3, kernel=kernel)
    n_got = walker.noisy_count_steps(th, dth, gamma, 0.001, 25, seed=3, kernel=kernel, model=controlled())
    for a, b in zip(n_want, n_got, strict=True):
        assert np.array_equal(a, b, equal_nan=True)


# ----------------------------------------------------------------------------------------------------
# Bad parameters
# ----------------------------------------------------------------------------------------------------


def _one_line(excinfo):
    msg = str(excinfo.value)
    assert msg and "\n" not in msg, msg
    return msg


@pytest.mark.parametrize(
    "name,params,needle",
    [
        ("controlled", {"hip_stiffness": -1.0}, "hip_stiffness"),
        ("controlled", {"hip_stiffness": 10.5}, "hip_stiffness"),
        ("controlled", {"hip_stiffness": float("nan")}, "hip_stiffness"),
        ("controlled", {"push_off": float("inf")}, "push_off"),
        ("controlled", {"push_off": -0.01}, "push_off"),
        ("controlled", {"push_off": 0.51}, "push_off"),
        ("controlled", {"push_off_gain": -1.0}, "push_off_gain"),
        ("controlled", {"push_off_gain": float("inf")}, "push_off_gain"),
        ("controlled", {"push_off_gain": float("nan")}, "push_off_gain"),
        ("controlled", {"push_off": "0.1"}, "push_off"),
        ("controlled", {"push_off": True}, "push_off"),
        ("controlled", {"stiffness": 1.0}, "stiffness"),
        ("simplest", {"push_off": 0.1}, "push_off"),
        ("kuo", {}, "kuo"),
    ],
)
def test_bad_parameters_are_one_line_value_errors(name, params, needle):
    with pytest.raises(ValueError) as e:
        build(name, **params)
    assert needle in _one_line(e)


@pytest.mark.parametrize("gamma", [0.0, -0.01, 0.1, float("nan"), float("inf")])
def test_slopes_out_of_range(gamma):
    with pytest.raises(ValueError) as e:
        walker.stride(0.2, -0.2, gamma, model=simplest())
    _one_line(e)
    with pytest.raises(ValueError) as e:
        walker.stride(0.2, -0.2, gamma)
    _one_line(e)
    if gamma == 0.0:  # level ground is the controlled walker's
        assert walker.stride(0.28, -0.34, 0.0, model=controlled(hip_stiffness=1.0, push_off=0.1))[3] == 0
    else:
        with pytest.raises(ValueError) as e:
            walker.stride(0.2, -0.2, gamma, model=controlled(push_off=0.1))
        _one_line(e)


def test_model_argument_must_be_a_model():
    with pytest.raises(ValueError) as e:
        walker.stride(0.2, -0.2, 0.011, model="controlled")
    _one_line(e)


@pytest.mark.parametrize("gamma,k,P", [(0.0, 0.0, 0.0), (0.0, 2.0, 0.0)])
def test_feedback_without_a_gait_is_a_one_line_value_error(gamma, k, P):
    """No period-1 gait to hold: level ground without push-off (no energy enters: every walk
    slows down and falls), with or without a hip spring."""
    assert find_gait(gamma, controlled(hip_stiffness=k, push_off=P).kernel_params()) is None
    m = controlled(hip_stiffness=k, push_off=P, push_off_gain=1.0)
    with pytest.raises(ValueError) as e:
        walker.stride(0.2, -0.2, gamma, model=m)
    assert "push_off_gain" in _one_line(e)
