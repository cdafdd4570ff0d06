"""The model's equations against the paper (eqs. 1-6) and the separatrix W^cs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import U_RANGE, V_RANGE
from scipy.integrate import solve_ivp

import walker
from walker import FALL_BACKWARD, FALL_INVALID, model

GAMMA = 0.011


def _random_states(n, seed):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-1.5, 1.5, n),
        rng.uniform(-3.0, 3.0, n),
        rng.uniform(-2.0, 2.0, n),
        rng.uniform(-3.0, 3.0, n),
        rng.uniform(0.001, 0.099, n),
    )


def test_rhs_satisfies_paper_equations():
    """walker.rhs solves the paper's eqs. (1)-(2) as written: theta1'' - sin(theta1 - gamma) = 0 and
    (cos theta2 - 1) theta1'' + theta2'' - theta1'^2 sin theta2 + sin(theta2 - theta1 + gamma) = 0,
    residuals below 1e-14 on 500 random states; the first and third components are the rates."""
    for th1, d1, th2, d2, g in zip(*_random_states(500, 0), strict=True):
        r0, dd1, r2, dd2 = model.rhs(th1, d1, th2, d2, g)
        assert r0 == d1 and r2 == d2
        assert abs(dd1 - math.sin(th1 - g)) < 1e-15
        res = (math.cos(th2) - 1.0) * dd1 + dd2 - d1 * d1 * math.sin(th2) + math.sin(th2 - th1 + g)
        assert abs(res) < 1e-14


def test_jump_is_paper_eq6():
    """T(theta1, theta1') = (-theta1, theta1' cos 2theta1, -2 theta1, cos 2theta1 (1 - cos 2theta1)
    theta1') (eq. 6), independently of theta2 and theta2'."""
    rng = np.random.default_rng(1)
    for th1, d1 in zip(rng.uniform(-0.6, 0.0, 200), rng.uniform(-1.5, 0.0, 200), strict=True):
        c = math.cos(2.0 * th1)
        expected = (-th1, d1 * c, -2.0 * th1, c * (1.0 - c) * d1)
        np.testing.assert_allclose(model.jump(th1, d1), expected, rtol=1e-15, atol=1e-300)


def test_section_state_is_on_t_of_h():
    """section_state gives theta2 = 2 theta1, theta2' = (1 - cos 2 theta1) theta1', the image of
    the heelstrike at (-theta1, theta1' / cos 2theta1) under T."""
    for th1, d1 in [(0.2, -0.2), (0.05, -0.9), (1.0, -0.1)]:
        s = model.section_state(th1, d1)
        assert s == (th1, d1, 2.0 * th1, (1.0 - math.cos(2.0 * th1)) * d1)
        j = model.jump(-th1, d1 / math.cos(2.0 * th1))
        np.testing.assert_allclose(j, s, rtol=1e-14, atol=1e-300)


def test_rotated_frame_roundtrip():
    """to_rotated and from_rotated are inverse: (u, v) = (theta1 + theta1', theta1 - theta1')."""
    u, v = np.meshgrid(np.linspace(*U_RANGE, 7), np.linspace(*V_RANGE, 5))
    th, dth = walker.from_rotated(u, v)
    np.testing.assert_allclose(th + dth, u, atol=1e-16)
    np.testing.assert_allclose(th - dth, v, atol=1e-16)
    uu, vv = walker.to_rotated(th, dth)
    np.testing.assert_allclose(uu, u, atol=1e-16)
    np.testing.assert_allclose(vv, v, atol=1e-16)


@pytest.mark.parametrize("gamma", [0.005, 0.011, 0.019])
def test_stance_energy_on_wcs_is_one(gamma):
    """On W^cs, E = theta1'^2/2 + cos(theta1 - gamma) is the saddle's energy 1 (to rounding), and
    energy_excess (E - 1 without cancellation) is zero to 1e-16; the numpy and numba forms agree
    and W^cu is its mirror."""
    th1 = np.linspace(gamma + 1e-3, 1.2, 50)
    w = walker.wcs(th1, gamma)
    assert np.all(w < 0.0)
    for a, b in zip(th1, w, strict=True):
        assert abs(walker.stance_energy(a, b, gamma) - 1.0) < 3e-16
        assert abs(walker.energy_excess(a, b, gamma)) < 1e-16
        assert model.wcs(a, gamma) == b
        assert walker.wcu(a, gamma) == -b


def _stance_fate(theta1, dtheta1, gamma):
    """Integrate only the stance equation (eq. 1): 'back' if theta1' turns positive before the
    leg reaches the upright theta1 = gamma, 'over' if it passes it."""

    def upright(t, s):
        return s[0] - gamma

    def turn(t, s):
        return s[1]

    upright.terminal = turn.terminal = True
    r = solve_ivp(
        lambda t, s: [s[1], math.sin(s[0] - gamma)],
        (0.0, 60.0),
        [theta1, dtheta1],
        method="DOP853",
        rtol=1e-13,
        atol=1e-13,
        events=[upright, turn],
    )
    if r.t_events[0].size:
        return "over"
    if r.t_events[1].size:
        return "back"
    return "undecided"


@pytest.mark.parametrize("theta1", [0.1, 0.3, 0.6, 1.0])
def test_wcs_separates_backward_falls(theta1):
    """Just below W^cs (|theta1'| smaller by 1e-6 relative) the walker falls backward, just above
    it passes the upright position: both by the walker's fall codes and by integrating the stance
    pendulum alone (no energy argument), so the formula -2 sin((theta1 - gamma)/2) is checked."""
    w = float(walker.wcs(theta1, GAMMA))
    below, above = w * (1.0 - 1e-6), w * (1.0 + 1e-6)
    assert walker.stride(theta1, below, GAMMA)[3] == FALL_BACKWARD
    assert walker.stride(theta1, above, GAMMA)[3] not in (FALL_BACKWARD, FALL_INVALID)
    assert _stance_fate(theta1, below, GAMMA) == "back"
    assert _stance_fate(theta1, above, GAMMA) == "over"


def test_contact_gap_vanishes_on_t_of_h_and_contact_rate_is_its_derivative():
    """contact_gap is zero on T(H) (the jump's image and section_state, eqs. 3 and 6), and
    contact_rate is its time derivative along the equations of motion: central differences of
    contact_gap on a scipy DOP853 solution (bounded step) agree to 1e-7."""
    for th1, d1 in [(-0.2, -0.3), (-0.05, -0.9), (-0.6, -0.1)]:
        a, _, c, _ = model.jump(th1, d1)
        assert model.contact_gap(a, c) == 0.0
        s = model.section_state(-th1, d1)
        assert model.contact_gap(s[0], s[2]) == 0.0
    sol = solve_ivp(
        lambda t, y: model.rhs(y[0], y[1], y[2], y[3], GAMMA),
        (0.0, 1.0),
        [0.2, -0.3, 0.3, 0.5],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        max_step=0.01,
        dense_output=True,
    )

    def gap(t):
        y = sol.sol(t)
        return model.contact_gap(y[0], y[2])

    h = 1e-4
    for t in (0.2, 0.5, 0.8):
        y = sol.sol(t)
        fd = (gap(t + h) - gap(t - h)) / (2 * h)
        assert abs(fd - model.contact_rate(y[1], y[3])) < 1e-7
