"""Properties of U, T and S that hold for every input (hypothesis).

Every example asserts something: 46-76 % of the window's points fall (backward at t = 0, or forward
with the hip on the ground), and those examples check the properties of a fall -- its cause against
the stance energy (computed here from its definition, not with walker's formula) and against the independent
scipy reference, the state and time the cause implies (walker.stride's and walker.heelstrike's
docstrings), and count_steps' zero steps -- instead of returning early.
"""

from __future__ import annotations

import math

import numpy as np
from conftest import U_RANGE, V_RANGE
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import ref_heelstrike

import walker
from walker import FALL_BACKWARD, FALL_CAUSES, FALL_CONTACT_AWAY, FALL_HIP_GROUND, FALL_NONE, FALL_TIMEOUT

GAMMAS = st.sampled_from([0.005, 0.011, 0.016, 0.019, 0.05])
U = st.floats(*U_RANGE)
V = st.floats(*V_RANGE)
# Wider than the figure windows: theta1 <= 0, theta1' > 0, large speeds.
TH_WIDE = st.floats(-0.3, 1.6)
DTH_WIDE = st.floats(-4.0, 1.0)
FEW = settings(max_examples=30, deadline=None)


def _point(u, v):
    th, dth = walker.from_rotated(u, v)
    return float(th), float(dth)


def _energy_excess_direct(theta1, dtheta1, gamma):
    """E - 1 = theta1'^2/2 + cos(theta1 - gamma) - 1 evaluated directly (not walker's cancellation-free
    form): absolute error ~3e-16, far below the 1e-13 the test leaves undecided."""
    return 0.5 * dtheta1 * dtheta1 + math.cos(theta1 - gamma) - 1.0


@FEW
@given(U, V, GAMMAS)
def test_stance_energy_conserved_along_a_step(u, v, gamma):
    """The stance energy E = theta1'^2/2 + cos(theta1 - gamma) decides the backward fall: in the window
    theta1 > gamma and theta1' < 0, so the stance leg passes upright exactly when E > 1 (E - 1 from
    the definition here, not from walker's formula). A backward fall is decided at t = 0 (NaN state,
    time 0); every other step, stepping or falling forward, keeps E to 1e-12 up to the state where it
    ended (a conservative pendulum)."""
    th, dth = _point(u, v)
    assert th > gamma and dth < 0.0  # the window's points
    state, t, f = walker.heelstrike(th, dth, gamma)
    excess = _energy_excess_direct(th, dth, gamma)
    if abs(excess) > 1e-13:  # beyond the rounding of the inputs' own energy
        assert (f == FALL_BACKWARD) == (excess < 0.0), (f, excess)
    if f == FALL_BACKWARD:
        assert np.isnan(state).all() and t == 0.0
        return
    e0 = 0.5 * dth * dth + math.cos(th - gamma)
    e1 = 0.5 * state[1] ** 2 + math.cos(state[0] - gamma)
    assert abs(e1 - e0) < 1e-12
    assert abs(walker.stance_energy(state[0], state[1], gamma) - e0) < 1e-12


@FEW
@given(U, V, GAMMAS)
def test_pre_impact_state_is_on_h(u, v, gamma):
    """A step ends on H (eqs. 3-5): 2 theta1 - theta2 = 0 (1e-12), theta1 < 0, 2 theta1' - theta2' < 0,
    after a positive time. A fall ends where its cause says (walker.heelstrike): backward at t = 0 with
    a NaN state; forward (hip on the ground, with or without a contact moving away) at theta1 = -pi/2
    (1e-12) after a positive time; a time-out at t_max. The cause of a fall equals the independent
    scipy reference's (tests/reference.py), except where the reference's margin says the orbit passes
    within 1e-6 of a boundary of D."""
    th, dth = _point(u, v)
    state, t, f = walker.heelstrike(th, dth, gamma)
    if f == FALL_NONE:
        assert abs(2.0 * state[0] - state[2]) < 1e-12
        assert state[0] < 0.0
        assert 2.0 * state[1] - state[3] < 0.0
        assert t > 0.0
        return
    if f == FALL_BACKWARD:
        assert np.isnan(state).all() and t == 0.0
    elif f in (FALL_HIP_GROUND, FALL_CONTACT_AWAY):
        assert abs(state[0] + 0.5 * math.pi) < 1e-12 and 0.0 < t < walker.DEFAULT_SETTINGS.t_max
    else:
        assert f == FALL_TIMEOUT and t == walker.DEFAULT_SETTINGS.t_max
    ref = ref_heelstrike(th, dth, gamma)
    assert ref.cause == f or ref.margin < 1e-6, (f, ref.cause, ref.margin)


@FEW
@given(st.floats(-1.5, 1.5), st.floats(-3.0, 3.0))
def test_jump_maps_into_t_of_h(theta1, dtheta1):
    """For any pre-impact (theta1, theta1'), T's output lies on T(H): theta2 = 2 theta1 and
    theta2' = (1 - cos 2 theta1) theta1'."""
    a, b, c, d = walker.jump(theta1, dtheta1)
    assert c == 2.0 * a
    assert math.isclose(d, (1.0 - math.cos(2.0 * a)) * b, rel_tol=1e-14, abs_tol=1e-300)


@FEW
@given(U, V, GAMMAS)
def test_stride_maps_t_of_h_into_itself(u, v, gamma):
    """S(T(H)) is in T(H): after a step the next point has theta1 > 0 (the jump of a heelstrike
    with theta1- < 0), and its full state is T of the pre-impact state. A fall (walker.stride's
    docstring): NaN next point, the time at which the fall was decided (0 exactly for the t = 0
    backward decision, positive otherwise) with heelstrike's cause and time, and count_steps takes 0
    steps with the same cause, its end state being the starting point."""
    th, dth = _point(u, v)
    a, b, t, f = walker.stride(th, dth, gamma)
    state, t2, f2 = walker.heelstrike(th, dth, gamma)
    assert f == f2 and t == t2
    if f != FALL_NONE:
        assert math.isnan(a) and math.isnan(b)
        assert (t == 0.0) == (f == FALL_BACKWARD) and t >= 0.0
        assert walker.count_steps(th, dth, gamma, 5) == (0, th, dth, f)
        return
    assert a > 0.0
    j = walker.jump(state[0], state[1])
    assert (a, b) == (j[0], j[1])
    n, _, _, _ = walker.count_steps(th, dth, gamma, 1)
    assert n == 1


@FEW
@given(st.lists(st.tuples(U, V), min_size=1, max_size=40), GAMMAS)
def test_deterministic_and_serial_equals_parallel(points, gamma):
    """Same input twice gives bit-identical output; count_steps on numba threads equals
    count_steps_serial exactly (no state is shared between points)."""
    th, dth = walker.from_rotated(*np.array(points).T)
    r1 = walker.stride(th, dth, gamma)
    r2 = walker.stride(th, dth, gamma)
    for x, y in zip(r1, r2, strict=True):
        np.testing.assert_array_equal(x, y)
    p = walker.count_steps(th, dth, gamma, 8)
    s = walker.count_steps_serial(th, dth, gamma, 8)
    for x, y in zip(p, s, strict=True):
        assert x.dtype == y.dtype
        np.testing.assert_array_equal(x, y)


@FEW
@given(st.lists(st.tuples(TH_WIDE, DTH_WIDE), min_size=1, max_size=30), GAMMAS)
def test_cause_codes_exhaustive(points, gamma):
    """Every code returned, on points far outside the windows too, is documented in FALL_CAUSES;
    count_steps' codes and counts are consistent (0 = walked all n_max steps)."""
    th, dth = np.array(points).T
    f = walker.stride(th, dth, gamma, t_max=20.0)[3]
    assert set(np.unique(f).tolist()) <= set(FALL_CAUSES)
    n, _, _, cf = walker.count_steps(th, dth, gamma, 4, t_max=20.0)
    assert set(np.unique(cf).tolist()) <= set(FALL_CAUSES)
    np.testing.assert_array_equal(cf == FALL_NONE, n == 4)
    np.testing.assert_array_equal(n == 0, f != FALL_NONE)


@FEW
@given(U, V, st.integers(1, 4), st.integers(1, 4), GAMMAS)
def test_broadcasting(u, v, rows, cols, gamma):
    """Scalars give Python scalars; a scalar broadcast against an array gives the array's shape
    with the scalar's values; heelstrike's state has a trailing axis of 4."""
    th, dth = _point(u, v)
    one = walker.stride(th, dth, gamma)
    assert all(isinstance(x, (float, int)) for x in one)
    grid = np.full((rows, cols), dth)
    many = walker.stride(th, grid, gamma)
    for x, y in zip(many, one, strict=True):
        assert x.shape == (rows, cols)
        np.testing.assert_array_equal(x, np.full((rows, cols), y))
    state, t, f = walker.heelstrike(np.full(cols, th), dth, gamma)
    assert state.shape == (cols, 4) and t.shape == (cols,) and f.shape == (cols,)
    n = walker.count_steps(np.full((rows, 1), th), np.full((1, cols), dth), gamma, 3)
    assert all(x.shape == (rows, cols) for x in n)
    assert walker.count_steps(th, dth, gamma, 3)[0] == n[0][0, 0]
