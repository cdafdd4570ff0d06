"""Convergence of the Taylor integrator and accuracy of its default settings."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import U_RANGE, V_RANGE
from reference import paper_rhs, post_impact, ref_stride
from scipy.integrate import solve_ivp

import walker
from walker import FALL_NONE, IntegratorSettings
from walker.integrate import flow_step, new_workspace

GAMMA = 0.011
START = (0.2, -0.2)  # a point of T(H) that takes a normal step (step time ~3.7)
T_END = 2.0

# Step counts per order chosen so the errors span [1e-12, 1e-3]: above the reference's floor
# (~1e-14) and inside the asymptotic regime.
STEPS = {4: [5, 10, 20, 40, 80], 6: [5, 8, 10, 16, 20, 32, 40], 8: [4, 5, 8, 10, 16, 20]}


def _tight(state0, t_end):
    return solve_ivp(
        paper_rhs, (0.0, t_end), state0, method="DOP853", rtol=3e-14, atol=3e-14, args=(GAMMA,)
    ).y[:, -1]


def _slope(hs, errs):
    hs, errs = np.asarray(hs), np.asarray(errs)
    keep = (errs > 1e-12) & (errs < 1e-2)
    assert keep.sum() >= 3, errs
    return np.polyfit(np.log(hs[keep]), np.log(errs[keep]), 1)[0]


def _flow_errors(order):
    s0 = post_impact(*START)
    ref = _tight(s0, T_END)
    ws = new_workspace()
    hs, errs = [], []
    for n in STEPS[order]:
        h = T_END / n
        x, v, y, w = s0[0] - GAMMA, s0[1], s0[2], s0[3]
        for _ in range(n):
            x, v, y, w = flow_step(x, v, y, w, order, h, (0.0, 0.0, 0.0, 0.0), ws)
        hs.append(h)
        errs.append(np.abs(np.array([x + GAMMA, v, y, w]) - ref).max())
    return hs, errs


@pytest.mark.parametrize("order", [4, 6, 8])
def test_flow_step_convergence_order(order):
    """With fixed steps h over t in [0, 2] the global error of flow_step of order k against a
    tight DOP853 solution falls like h^k: the fitted slope of log(error) on log(h) is k +- 0.7."""
    hs, errs = _flow_errors(order)
    slope = _slope(hs, errs)
    print(f"order {order}: slope {slope:.2f}, errors {np.array(errs)}")
    assert abs(slope - order) < 0.7


@pytest.mark.parametrize("order", [4, 6, 8])
def test_flow_step_converges(order):
    """Whatever its exact order, fixed-step flow_step converges to the reference, at least like
    h^(k-1) (so the Taylor recurrences for sin/cos and the Cauchy products are right)."""
    hs, errs = _flow_errors(order)
    slope = _slope(hs, errs)
    assert slope > order - 1.3
    assert min(errs) < 1e-6


def _stride_errors(order, ns):
    ref = ref_stride(*START, GAMMA, rtol=3e-14, atol=3e-14)
    hs, errs = [], []
    for n in ns:
        h = ref[2] / n
        s = IntegratorSettings(order=order, tol=1e300, h_max=h)
        k = walker.stride(*START, GAMMA, settings=s)
        assert k[3] == FALL_NONE
        hs.append(h)
        errs.append(max(abs(k[0] - ref[0]), abs(k[1] - ref[1]), abs(k[2] - ref[2])))
    return hs, errs


@pytest.mark.parametrize("order", [6, 8])
def test_stride_convergence_order(order):
    """Through the whole stride (event located on the Taylor polynomial, then the jump), fixed-step
    settings ``IntegratorSettings(order=k, tol=1e300, h_max=h)`` give errors on S that fall like h^k."""
    hs, errs = _stride_errors(order, [14, 20, 28, 40, 56] if order == 6 else [6, 8, 10, 14, 20])
    slope = _slope(hs, errs)
    print(f"stride order {order}: slope {slope:.2f}")
    assert abs(slope - order) < 0.7


def test_default_settings_accuracy():
    """walker.DEFAULT_SETTINGS (order 20, tol 1e-14, h_max 1.0) is documented and its error on S
    (theta1_next, theta1'_next, step time) is below 1e-11 against the tightest reference
    (rtol = atol = 3e-14), on 12 window points that step."""
    s = walker.DEFAULT_SETTINGS
    assert (s.order, s.tol, s.h_max) == (20, 1e-14, 1.0)
    rng = np.random.default_rng(3)
    u = rng.uniform(*U_RANGE, 200)
    v = rng.uniform(*V_RANGE, 200)
    th, dth = walker.from_rotated(u, v)
    a, b, t, f = walker.stride(th, dth, GAMMA)
    idx = np.nonzero(f == FALL_NONE)[0][:12]
    assert idx.size == 12
    err = 0.0
    for i in idx:
        r = ref_stride(th[i], dth[i], GAMMA, rtol=3e-14, atol=3e-14)
        assert r[3] == FALL_NONE
        err = max(err, abs(a[i] - r[0]), abs(b[i] - r[1]), abs(t[i] - r[2]))
    print(f"default settings: max error on S and step time = {err:.2e}")
    assert err < 1e-11


def test_settings_validation():
    """Invalid integrator settings raise ValueError (order outside [2, 40], non-positive values)."""
    for kw in ({"order": 1}, {"order": 41}, {"order": 4.0}, {"tol": 0.0}, {"h_max": -1.0}, {"t_max": np.inf}):
        with pytest.raises(ValueError):
            IntegratorSettings(**kw)
