"""Properties of U, T and S that hold for every input (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from conftest import U_RANGE, V_RANGE
from hypothesis import given, settings
from hypothesis import strategies as st

import walker
from walker import FALL_BACKWARD, FALL_CAUSES, FALL_NONE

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


@FEW
@given(U, V, GAMMAS)
def test_stance_energy_conserved_along_a_step(u, v, gamma):
    """E = theta1'^2/2 + cos(theta1 - gamma) at the pre-impact state (or where the walker fell
    forward) equals E at the start to 1e-12: theta1 obeys a conservative pendulum equation."""
    th, dth = _point(u, v)
    state, t, f = walker.heelstrike(th, dth, gamma)
    if f == FALL_BACKWARD:
        return
    e0 = 0.5 * dth * dth + math.cos(th - gamma)
    e1 = 0.5 * state[1] ** 2 + math.cos(state[0] - gamma)
    assert abs(e1 - e0) < 1e-12
    assert abs(walker.stance_energy(state[0], state[1], gamma) - e0) < 1e-12


@FEW
@given(U, V, GAMMAS)
def test_pre_impact_state_is_on_h(u, v, gamma):
    """The state U returns satisfies the heelstrike conditions (eqs. 3-5): 2 theta1 - theta2 = 0
    (1e-12), theta1 < 0, 2 theta1' - theta2' < 0; the step took a positive time."""
    th, dth = _point(u, v)
    state, t, f = walker.heelstrike(th, dth, gamma)
    if f != FALL_NONE:
        return
    assert abs(2.0 * state[0] - state[2]) < 1e-12
    assert state[0] < 0.0
    assert 2.0 * state[1] - state[3] < 0.0
    assert t > 0.0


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
    with theta1- < 0), and its full state is T of the pre-impact state."""
    th, dth = _point(u, v)
    a, b, t, f = walker.stride(th, dth, gamma)
    if f != FALL_NONE:
        assert math.isnan(a) and math.isnan(b)
        return
    assert a > 0.0
    state, t2, _ = walker.heelstrike(th, dth, gamma)
    j = walker.jump(state[0], state[1])
    assert (a, b) == (j[0], j[1]) and t == t2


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
