"""The Jacobian of the stride map S on T(H) from the variational equations, integrated with the stride.

Coordinates: a point of T(H) is ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); inside the kernel, as
in :mod:`walker.integrate`, ``x = theta1 - gamma``, ``v = theta1'``, ``y = theta2``, ``w = theta2'``.

**Tangent flow.** Two tangent vectors ``(a, a', b, b')`` (the derivatives of ``(x, v, y, w)`` with
respect to ``theta1`` and ``theta1'`` of the start) obey the variational equations of
``x'' = sin x``, ``y'' = sin x + R sin y`` with ``R = (x')^2 - cos x = 2 E - 3 cos x`` (the form the
integrator uses, ``E`` the conserved stance energy)::

    a'' = cos(x) a
    b'' = cos(x) a + dR sin(y) + R cos(y) b,      dR = 2 v0 a'(0) + sin(x0) a(0) + 3 (sin(x) a - sin(x0) a(0))

Their Taylor coefficients follow from the series of ``sin x``, ``cos x``, ``sin y``, ``cos y`` that the
integrator's recurrence already holds for the step (Cauchy products, one per term), so they are the
exact derivatives of the step's Taylor polynomial with respect to the step's start. The steps (sizes,
heelstrike time) are the single-point kernel's own, taken with the same arithmetic: the stride this
module returns is :func:`walker.stride`'s, bit for bit.

**Event and jump.** With ``Phi`` the 4x2 tangent at the heelstrike time ``t*``, ``f`` the vector
field there and ``g = 2 theta1 - theta2``, ``dt*/dz = -(grad g . Phi) / (grad g . f)`` (the contact
rate ``2 theta1' - theta2'`` in the denominator), and
``dS = dT . (Phi + f dt*/dz)`` with ``dT`` the derivative of the jump ``(theta1, theta1') ->
(-theta1, cos(2 theta1) theta1')``.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .events import EV_HEEL, EV_HIP, _dpoly, _poly, _poly2, locate_heelstrike
from .integrate import (
    _C,
    _CY,
    _G,
    _S,
    _SY,
    _X,
    _Y,
    FALL_BACKWARD,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
    WS_COLS,
    WS_ROWS,
    step_size,
    taylor_coefficients,
)
from .models.equations import falls_backward, impact, impact_jacobian, section_state, tangent_coefficient

__all__ = ["stride_jacobian"]

# Rows of the tangent workspace: the position series of the two tangent vectors (a, b of each), the
# series of dR and of R cos y.
_A0, _B0, _A1, _B1, _DR, _RC = range(6)
_VS_ROWS = 6


@njit(cache=True, nogil=True)
def _tangent_coefficients(ws, vs, order, mp, tang):
    """Fill the rows ``_A0.._B1`` of ``vs`` with the Taylor coefficients (degree ``order + 1``) of the
    two tangent vectors started at the columns of ``tang`` (4x2, ``(a, a', b, b')``), on the step
    whose series ``taylor_coefficients`` left in ``ws``."""
    S = ws[_S]
    C = ws[_C]
    SY = ws[_SY]
    CY = ws[_CY]
    v0 = ws[_X][1]
    r0 = v0 * v0 - C[0]
    RC = vs[_RC]
    for k in range(order):
        acc = r0 * CY[k]
        for i in range(1, k + 1):
            acc -= 3.0 * C[i] * CY[k - i]
        RC[k] = acc
    DR = vs[_DR]
    for col in range(2):
        A = vs[_A0 + 2 * col]
        B = vs[_B0 + 2 * col]
        A[0] = tang[0, col]
        A[1] = tang[1, col]
        B[0] = tang[2, col]
        B[1] = tang[3, col]
        for k in range(order):
            ca = 0.0
            sa = 0.0
            for i in range(k + 1):
                ca += C[i] * A[k - i]
                sa += S[i] * A[k - i]
            DR[k] = 2.0 * v0 * A[1] + S[0] * A[0] if k == 0 else 3.0 * sa
            q = 0.0
            for i in range(k + 1):
                q += DR[i] * SY[k - i] + RC[i] * B[k - i]
            A[k + 2], B[k + 2] = tangent_coefficient(k, ca, q, B[k], mp)


@njit(cache=True, nogil=True)
def _advance_tangent(vs, n, tau, tang):
    for col in range(2):
        A = vs[_A0 + 2 * col]
        B = vs[_B0 + 2 * col]
        tang[0, col] = _poly(A, n, tau)
        tang[1, col] = _dpoly(A, n, tau)
        tang[2, col] = _poly(B, n, tau)
        tang[3, col] = _dpoly(B, n, tau)


@njit(cache=True, nogil=True)
def _stride_jac_one(theta1, dtheta1, gamma, mp, cfg, ws, vs, tang, jac):
    """One stride with its Jacobian: returns ``(theta1+, theta1'+, t, cause)`` as
    ``walker.stride._stride_one`` and writes the 2x2 Jacobian of S into ``jac`` (NaN after a fall).
    The loop is :func:`walker.integrate.integrate_step`'s, step for step, plus the tangent flow."""
    nan = np.nan
    order, tol, h_max, t_max, dt_scan = cfg
    jac[:, :] = nan
    if not (math.isfinite(theta1) and math.isfinite(dtheta1)) or theta1 <= 0.0:
        return nan, nan, 0.0, FALL_INVALID
    if falls_backward(theta1, dtheta1, gamma):
        return nan, nan, 0.0, FALL_BACKWARD
    th1, v, y, w = section_state(theta1, dtheta1)
    x = th1 - gamma
    s2, c2 = math.sin(2.0 * theta1), math.cos(2.0 * theta1)
    tang[0, 0], tang[1, 0], tang[2, 0], tang[3, 0] = 1.0, 0.0, 2.0, 2.0 * s2 * dtheta1
    tang[0, 1], tang[1, 1], tang[2, 1], tang[3, 1] = 0.0, 1.0, 0.0, 1.0 - c2
    X = ws[_X]
    Y = ws[_Y]
    G = ws[_G]
    touched = False
    t = 0.0
    n = order + 1
    while True:
        taylor_coefficients(x, v, y, w, order, mp, ws)
        _tangent_coefficients(ws, vs, order, mp, tang)
        h = step_size(X[order], Y[order], X[order + 1], Y[order + 1], order, tol, h_max)
        last = False
        if t + h >= t_max:
            h = t_max - t
            last = True
        x_end, v_end = _poly2(X, n, h)
        th_end = x_end + gamma
        if th_end < 0.0:
            ev, tau, touched = locate_heelstrike(X, Y, G, n, h, x, gamma, th_end, dt_scan, touched)
            if ev == EV_HEEL:
                xm = _poly(X, n, tau)
                vm = _dpoly(X, n, tau)
                wm = _dpoly(Y, n, tau)
                _advance_tangent(vs, n, tau, tang)
                th_m = xm + gamma
                th1p, d1p, _, _ = impact(th_m, vm, gamma, mp)
                rate = 2.0 * vm - wm  # grad g . f, g = 2 theta1 - theta2
                sx = math.sin(xm)
                j11, j12, j21, j22 = impact_jacobian(th_m, vm, gamma, mp)
                for col in range(2):
                    dt = -(2.0 * tang[0, col] - tang[2, col]) / rate
                    d_th = tang[0, col] + vm * dt
                    d_v = tang[1, col] + sx * dt
                    jac[0, col] = j11 * d_th + j12 * d_v
                    jac[1, col] = j21 * d_th + j22 * d_v
                return th1p, d1p, t + tau, FALL_NONE
            if ev == EV_HIP:
                return nan, nan, t + tau, FALL_CONTACT_AWAY if touched else FALL_HIP_GROUND
        x, v = x_end, v_end
        y, w = _poly2(Y, n, h)
        _advance_tangent(vs, n, h, tang)
        t += h
        if last:
            return nan, nan, t, FALL_TIMEOUT
        if x > 0.0 and v > 0.0:
            return nan, nan, t, FALL_BACKWARD


@njit(cache=True, nogil=True)
def _stride_jac_many(th, dth, gamma, mp, cfg, o_th, o_dth, o_t, o_f, o_jac):
    ws = np.zeros((WS_ROWS, WS_COLS))
    vs = np.zeros((_VS_ROWS, WS_COLS))
    tang = np.zeros((4, 2))
    jac = np.zeros((2, 2))
    for i in range(th.size):
        a, b, t, f = _stride_jac_one(th[i], dth[i], gamma, mp, cfg, ws, vs, tang, jac)
        o_th[i] = a
        o_dth[i] = b
        o_t[i] = t
        o_f[i] = f
        o_jac[i] = jac


def stride_jacobian(theta1, dtheta1, gamma, *, t_max=None, settings=None, model=None):
    """One step of S with its Jacobian, from the variational equations (module docstring).

    **Arguments** as :func:`walker.stride`. **Returns** ``(theta1_next, dtheta1_next, step_time,
    fall, jacobian)``: the first four exactly as :func:`walker.stride` returns them (bit for bit), and
    ``jacobian`` of shape ``broadcast + (2, 2)``, ``d(theta1_next, dtheta1_next) / d(theta1,
    theta1')`` (dimensionless, time in sqrt(l/g)), NaN where the walker fell.
    """
    from .stride import _stride_inputs

    gamma, mp, shape, fa, fb, s, (o1, o2, ot, of) = _stride_inputs(
        theta1, dtheta1, gamma, settings, t_max, model
    )
    oj = np.empty((fa.size, 2, 2))
    _stride_jac_many(fa, fb, gamma, mp, s.args(), o1, o2, ot, of, oj)
    res = (
        o1.reshape(shape),
        o2.reshape(shape),
        ot.reshape(shape),
        of.reshape(shape),
        oj.reshape(shape + (2, 2)),
    )
    if shape == ():
        return float(res[0]), float(res[1]), float(res[2]), int(res[3]), res[4]
    return res
