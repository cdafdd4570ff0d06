"""Taylor-series integrator for one step of the walker, with exact heelstrike location.

Why a Taylor method: the right-hand side needs only ``sin``/``cos`` of ``theta1 - gamma`` and of
``theta2``; their Taylor coefficients follow from cheap recurrences (``S' = C x'``, ``C' = -S x'``),
and the conserved stance energy turns ``(x')^2 - cos x`` into ``2E - 3 cos x``, so one step of order
N costs four transcendental calls and about ``5 N^2 / 2`` multiply-adds, and gives the solution on
the whole step as a polynomial (about 7 steps a stride at the default tolerance). The radius of
convergence of the solution is about pi/2 everywhere (the separatrix solution ``4 atan(e^t) - pi``
has its poles at ``t = +-i pi/2``), even near the saddle, so steps stay large during slow passages.

Event location works on that polynomial (the integrator's own interpolant): :mod:`walker.events`
scans the heelstrike function ``g = 2 theta1 - theta2`` and its derivative on sub-intervals no longer
than ``dt_scan``; a sign change of ``g'`` inside a sub-interval triggers a search for the extremum, so
a grazing contact (``g`` rising just above zero and falling back within a few hundredths) is never
stepped over. Where a bound on ``|g'|`` over the step shows that ``g`` cannot change sign for longer
than ``dt_scan``, the scan skips ahead by that much (no contact can be missed there). Roots are
refined with a safeguarded Newton iteration to machine precision.

This is the single-point kernel (``stride``, ``heelstrike``, ``orbit`` and everything built on them);
:mod:`walker.lanes` advances several points in lockstep with the same arithmetic per point.

Coordinates inside the kernel: ``x = theta1 - gamma`` (so the saddle is at ``x = 0``), ``v = theta1'``,
``y = theta2``, ``w = theta2'``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from ._jit import njit
from .events import EV_HEEL, EV_HIP, _dpoly, _poly, _poly2, locate_heelstrike
from .models.equations import falls_backward, section_state, swing_coefficient, swing_start

__all__ = [
    "IntegratorSettings",
    "DEFAULT_SETTINGS",
    "COUNTING_SETTINGS",
    "check_settings",
    "MAX_ORDER",
    "DEFAULT_ORDER",
    "DEFAULT_TOL",
    "DEFAULT_H_MAX",
    "DEFAULT_T_MAX",
    "DEFAULT_DT_SCAN",
    "FALL_NONE",
    "FALL_BACKWARD",
    "FALL_HIP_GROUND",
    "FALL_CONTACT_AWAY",
    "FALL_TIMEOUT",
    "FALL_INVALID",
    "FALL_CAUSES",
    "new_workspace",
    "WS_COLS",
    "WS_ROWS",
    "taylor_coefficients",
    "step_size",
    "flow_step",
    "falls_backward",
    "integrate_step",
    "integrate_state",
    "STOPPED",
]

MAX_ORDER = 40
DEFAULT_ORDER = 20
DEFAULT_TOL = 1e-14
DEFAULT_H_MAX = 1.0
DEFAULT_T_MAX = 60.0
DEFAULT_DT_SCAN = 0.05
_H_MIN = 1e-3
# Fused multiply-adds only: no flag that assumes finite values (NaN and inf must propagate to the
# checks), and no reassociation: LLVM then vectorizes the short reversed sums of the recurrences
# badly, slower than scalar code with two partial sums.
_FM = {"contract"}


@dataclass(frozen=True)
class IntegratorSettings:
    """Accuracy knobs of the Taylor integrator.

    ``order``: Taylor order (2..40); ``tol``: absolute bound on the last Taylor terms per step,
    which sets the step size; ``h_max``: largest step (time units); ``t_max``: a step that has not
    hit the ground by then is a fall (``FALL_TIMEOUT``); ``dt_scan``: longest sub-interval on which
    the heelstrike function is scanned for sign changes and extrema.
    """

    order: int = DEFAULT_ORDER
    tol: float = DEFAULT_TOL
    h_max: float = DEFAULT_H_MAX
    t_max: float = DEFAULT_T_MAX
    dt_scan: float = DEFAULT_DT_SCAN

    def __post_init__(self):
        if not (isinstance(self.order, (int, np.integer)) and 2 <= self.order <= MAX_ORDER):
            raise ValueError(f"integrator order must be an integer in [2, {MAX_ORDER}]")
        for name in ("tol", "h_max", "t_max", "dt_scan"):
            val = getattr(self, name)
            if isinstance(val, bool) or not (
                isinstance(val, (int, float)) and math.isfinite(val) and val > 0
            ):
                raise ValueError(f"integrator {name} must be a positive finite number, got {val!r}")

    def args(self):
        return (
            int(self.order),
            float(self.tol),
            float(self.h_max),
            float(self.t_max),
            float(self.dt_scan),
        )


DEFAULT_SETTINGS = IntegratorSettings()

# The settings for step counting (count_steps over grids: the pipeline's steps stage), named apart
# so that counting could be switched to a cheaper integrator without touching orbits and multipliers.
# They are the defaults: on the 1024^2 rotated window at gamma 0.011, 0.016, 0.0178 and 0.019 (with
# the pipeline's capture) every looser tolerance tried changed the counts of some points, where a
# much tighter integrator sides with the default (docs/NUMERICS.md, "Settings for counting").
COUNTING_SETTINGS = DEFAULT_SETTINGS


def check_settings(value):
    """``value``: None (the defaults) or an :class:`IntegratorSettings`, returned as is; ValueError
    (one line) otherwise."""
    if value is not None and not isinstance(value, IntegratorSettings):
        raise ValueError(
            f"settings must be a walker.IntegratorSettings or None, got {_checks.describe(value)}"
        )
    return value


# Why a stride ended: the one table of the cause codes (the kernels return them as int8, the steps
# store's ``fall`` holds them, its attr ``fall_codes`` is this table) and their messages. Every code
# is produced by some start: tests/test_fall_causes.py walks the table.
FALL_CAUSES = {
    (FALL_NONE := 0): "stepped: admissible heelstrike (2th1-th2=0, th1<0, 2th1'-th2'<0)",
    (FALL_BACKWARD := 1): "fell backward: stance energy below the saddle's on its far side",
    (FALL_HIP_GROUND := 2): "fell forward: hip hit the ground (th1=-pi/2), swing foot never touched",
    (FALL_CONTACT_AWAY := 3): (
        "fell forward: hip hit the ground (th1=-pi/2), swing foot touched the slope only moving "
        "away (2th1'-th2'>=0)"
    ),
    (FALL_TIMEOUT := 4): "no admissible heelstrike before t_max (slow passage near the saddle)",
    # Non-finite starts: the public functions raise ValueError before any kernel runs; the kernels'
    # own guard (which also answers this code) only keeps NaN out of the integration.
    (FALL_INVALID := 5): "not a post-impact state: the start has theta1 <= 0",
}

# Rows of the workspace.
_X, _Y, _S, _C, _SY, _CY, _V, _G, _W = range(9)
WS_ROWS = 9


# Columns of the workspace: a method of order N keeps N + 2 coefficients of theta1 - gamma and theta2
# (degree N + 1), so that the velocities, their derivatives, are of degree N.
WS_COLS = MAX_ORDER + 2


def new_workspace():
    """Scratch array for :func:`integrate_step` (one per thread)."""
    return np.zeros((WS_ROWS, WS_COLS))


@njit(cache=True, nogil=True, fastmath=_FM, inline="always")
def _terms(V, W, S, C, SY, CY, k, j):
    # Term j of the five sums of coefficient k: sin x, cos x, sin y, cos y and cos x * sin y.
    jx = V[j - 1]
    jy = W[j - 1]
    syj = SY[k - j]
    return jx * C[k - j], jx * S[k - j], jy * CY[k - j], jy * syj, C[j] * syj


@njit(cache=True, nogil=True, fastmath=_FM, inline="always")
def _add5(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4]


@njit(cache=True, nogil=True, fastmath=_FM)
def taylor_coefficients(x, v, y, w, order, mp, ws):
    """Fill ``ws[_X]``, ``ws[_Y]`` with the normalized Taylor coefficients, up to degree
    ``order + 1``, of ``x(t) = theta1 - gamma`` and ``y(t) = theta2`` about the current state (so the
    velocities ``x'``, ``y'`` are known to degree ``order``: a method of order ``order``), for the
    model of the kernel parameters ``mp`` (its accelerations: :mod:`walker.models.equations`)."""
    X = ws[_X]
    Y = ws[_Y]
    S = ws[_S]
    C = ws[_C]
    SY = ws[_SY]
    CY = ws[_CY]
    V = ws[_V]  # V[j] = (j + 1) X[j + 1]: coefficients of x', reused by the sin/cos recurrences
    W = ws[_W]  # W[j] = (j + 1) Y[j + 1]: coefficients of y'
    X[0] = x
    X[1] = v
    Y[0] = y
    Y[1] = w
    V[0] = v
    W[0] = w
    S[0] = math.sin(x)
    C[0] = math.cos(x)
    SY[0] = math.sin(y)
    CY[0] = math.cos(y)
    # The swing equation needs R = (x')^2 - cos x. The stance energy E = (x')^2 / 2 + cos x is
    # conserved, so R = 2E - 3 cos x: R's series is r0 - 3 (C - C[0]) and no Cauchy product for
    # (x')^2 is needed; Q = R * sin(y) then shares the loop of the sin/cos recurrences.
    r0 = v * v - C[0]
    X[2], Y[2] = swing_start(S[0], r0, SY[0], y, mp)
    V[1] = 2.0 * X[2]
    W[1] = 2.0 * Y[2]
    # Y[k] and Y[k + 1] kept in registers for the spring's term: a load of Y[k] after the stores
    # into the workspace's other rows (which LLVM cannot prove apart) would wait on them.
    yk, yk1 = w, Y[2]
    for k in range(1, order):
        C[k] = 0.0  # its term j = k of q is added below, once C[k] is known
        # Two interleaved partial sums per series: the loop is bound by the latency of the
        # accumulating multiply-adds, not by their number.
        a0 = (0.0, 0.0, 0.0, 0.0, 0.0)
        a1 = a0
        j = 1
        for _ in range(k // 2):
            a0 = _add5(a0, _terms(V, W, S, C, SY, CY, k, j))
            a1 = _add5(a1, _terms(V, W, S, C, SY, CY, k, j + 1))
            j += 2
        if j <= k:
            a0 = _add5(a0, _terms(V, W, S, C, SY, CY, k, j))
        s, c, sy, cy, q = _add5(a0, a1)
        S[k] = s / k
        C[k] = -c / k
        SY[k] = sy / k
        CY[k] = -cy / k
        xn, yn = swing_coefficient(k, S[k], C[k], SY[k], q, r0, SY[0], yk, mp)
        X[k + 2] = xn
        Y[k + 2] = yn
        yk, yk1 = yk1, yn
        V[k + 1] = (k + 2) * xn
        W[k + 1] = (k + 2) * yn


@njit(cache=True, nogil=True, inline="always")
def step_size(x_n, y_n, x_n1, y_n1, order, tol, h_max):
    """Step size (time units) from the last two Taylor coefficients of ``theta1 - gamma`` and
    ``theta2`` (``x_n, y_n`` of degree ``order``, ``x_n1, y_n1`` of degree ``order + 1``): Jorba & Zou
    (2005), the last two terms of the velocity series bound the local truncation error."""
    a1 = order * max(abs(x_n), abs(y_n))
    a2 = (order + 1) * max(abs(x_n1), abs(y_n1))
    h = h_max
    # h^(order-1) a1 <= tol and h^order a2 <= tol; check the first against the second's h before
    # paying for a second power (both bound the same truncation error, the first is rarely binding).
    if a2 > 0.0:
        h = min(h, (tol / a2) ** (1.0 / order))
    if a1 > 0.0 and a1 * h ** (order - 1) > tol:
        h = min(h, (tol / a1) ** (1.0 / (order - 1)))
    return max(h, _H_MIN)


@njit(cache=True, nogil=True)
def flow_step(x, v, y, w, order, h, mp, ws):
    """Advance the state by ``h`` with one Taylor step of the given order (coefficients must not be
    stale: this computes them). Returns the new ``(x, v, y, w)``; used by the convergence tests."""
    taylor_coefficients(x, v, y, w, order, mp, ws)
    X = ws[_X]
    Y = ws[_Y]
    n = order + 1
    return _poly(X, n, h), _dpoly(X, n, h), _poly(Y, n, h), _dpoly(Y, n, h)


@njit(cache=True, nogil=True)
def integrate_step(theta1, dtheta1, gamma, mp, cfg, ws):
    """Flow U from the point ``(theta1, theta1')`` of T(H) to the first admissible heelstrike, for
    the model of the kernel parameters ``mp`` (``walker.models.Model.kernel_params``) with the
    integrator settings ``cfg = (order, tol, h_max, t_max, dt_scan)``
    (``walker.stride.IntegratorSettings.args``).

    Returns ``(theta1-, theta1'-, theta2-, theta2'-, t, cause)``: the pre-impact state on H and the
    time of the heelstrike, with ``cause == FALL_NONE``; or, if the walker falls first, the state
    where the fall was decided (NaN for the t = 0 decisions), the time of the fall, and its cause code.
    """
    nan = np.nan
    if not (math.isfinite(theta1) and math.isfinite(dtheta1)) or theta1 <= 0.0:
        return nan, nan, nan, nan, 0.0, FALL_INVALID
    if falls_backward(theta1, dtheta1, gamma):
        return nan, nan, nan, nan, 0.0, FALL_BACKWARD
    th1, v, y, w = section_state(theta1, dtheta1)
    return integrate_state(th1, v, y, w, gamma, mp, cfg, ws, 0.0, math.inf)


# integrate_state's cause when it stopped at t_stop (no heelstrike and no fall before).
STOPPED = -1


@njit(cache=True, nogil=True, inline="always")
def integrate_state(theta1, dtheta1, theta2, dtheta2, gamma, mp, cfg, ws, t0, t_stop):
    """The flow from the full state ``(theta1, theta1', theta2, theta2')`` at time ``t0`` (a point
    inside a step, as after a push) to the first admissible heelstrike, or to ``t_stop`` if that comes
    first (``math.inf``: never). Returns ``(theta1, theta1', theta2, theta2', t, cause)`` as
    :func:`integrate_step`, with ``cause == STOPPED`` and the state at ``t_stop`` when it stopped
    there; ``t_max`` (of ``cfg``) counts from the step's start, time 0."""
    order, tol, h_max, t_max, dt_scan = cfg
    x = theta1 - gamma
    v = dtheta1
    y = theta2
    w = dtheta2
    X = ws[_X]
    Y = ws[_Y]
    G = ws[_G]
    touched = False
    t = t0
    n = order + 1  # degree of the position polynomials
    while True:
        taylor_coefficients(x, v, y, w, order, mp, ws)
        h = step_size(X[order], Y[order], X[order + 1], Y[order + 1], order, tol, h_max)
        last = False
        if t + h >= t_max:
            h = t_max - t
            last = True
        stop = t + h >= t_stop
        if stop:
            h = t_stop - t
            last = False
        x_end, v_end = _poly2(X, n, h)
        th_end = x_end + gamma
        if th_end < 0.0:
            ev, tau, touched = locate_heelstrike(X, Y, G, n, h, x, gamma, th_end, dt_scan, touched)
            if ev == EV_HEEL:
                return (
                    _poly(X, n, tau) + gamma,
                    _dpoly(X, n, tau),
                    _poly(Y, n, tau),
                    _dpoly(Y, n, tau),
                    t + tau,
                    FALL_NONE,
                )
            if ev == EV_HIP:
                cause = FALL_CONTACT_AWAY if touched else FALL_HIP_GROUND
                return (
                    _poly(X, n, tau) + gamma,
                    _dpoly(X, n, tau),
                    _poly(Y, n, tau),
                    _dpoly(Y, n, tau),
                    t + tau,
                    cause,
                )
        x, v = x_end, v_end
        y, w = _poly2(Y, n, h)
        t += h
        if stop:
            return x + gamma, v, y, w, t_stop, STOPPED
        if last:
            return x + gamma, v, y, w, t, FALL_TIMEOUT
        if x > 0.0 and v > 0.0:
            # Turned back on the far side: only reachable through rounding next to W^s.
            return x + gamma, v, y, w, t, FALL_BACKWARD
