"""The stride drivers' kernels: one stride S = T o U, strides over arrays, the orbit of a point, and
the one step-counting driver for deterministic and rough slopes.

Every kernel takes the slope ``gamma`` (rad; the ground, not the walker), the model's kernel
parameters ``mp`` (``walker.models.Model.kernel_params``) and the integrator settings ``cfg =
(order, tol, h_max, t_max, dt_scan)`` (``walker.integrate.IntegratorSettings.args``): a new model
parameter is a field of ``mp``, not an argument of every kernel. The public drivers are in
:mod:`walker.stride` and :mod:`walker.noise`.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit, prange
from .capture import captured
from .integrate import FALL_NONE, WS_COLS, WS_ROWS, integrate_step
from .models.equations import impact
from .philox import slope_draw

__all__ = [
    "stride_points",
    "stride_one",
    "stride_many",
    "heelstrike_many",
    "count_one",
    "count_range",
    "count_serial",
    "count_parallel",
    "orbit_kernel",
]


@njit(cache=True, nogil=True)
def stride_one(theta1, dtheta1, gamma, mp, cfg, ws):
    """One stride from ``(theta1, theta1')`` on T(H): ``(theta1+, theta1'+, t, cause)`` (NaN point
    after a fall; ``t`` the step's duration or the time the fall was decided)."""
    th1m, d1m, _, _, t, cause = integrate_step(theta1, dtheta1, gamma, mp, cfg, ws)
    if cause != FALL_NONE:
        return np.nan, np.nan, t, cause
    th1p, d1p, _, _ = impact(th1m, d1m, gamma, mp)
    return th1p, d1p, t, cause


@njit(cache=True, nogil=True)
def stride_many(th, dth, gamma, mp, cfg, out_th, out_dth, out_t, out_f):
    """:func:`stride_one` for every point of the flat arrays ``th``, ``dth``."""
    ws = np.zeros((WS_ROWS, WS_COLS))
    for i in range(th.size):
        a, b, t, f = stride_one(th[i], dth[i], gamma, mp, cfg, ws)
        out_th[i] = a
        out_dth[i] = b
        out_t[i] = t
        out_f[i] = f


@njit(cache=True, nogil=True)
def heelstrike_many(th, dth, gamma, mp, cfg, out, out_t, out_f):
    """The pre-impact state (rows of ``out``), time and cause of the first heelstrike of each point."""
    ws = np.zeros((WS_ROWS, WS_COLS))
    for i in range(th.size):
        a, b, c, d, t, f = integrate_step(th[i], dth[i], gamma, mp, cfg, ws)
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
        out_t[i] = t
        out_f[i] = f


@njit(cache=True, nogil=True)
def count_one(th, dth, gamma, sigma, key, index, n_max, mp, cfg, ws, cap):
    """Strides from ``(th, dth)`` until a fall or ``n_max``: ``(steps, theta1_end, dtheta1_end,
    cause)``. Stride ``k`` is taken on ``walker.philox.slope_draw(gamma, sigma, key, index, k)``
    (exactly ``gamma`` for ``sigma == 0``: the deterministic map). ``cap``: a
    ``walker.capture.CaptureIndex`` (``NO_CAPTURE`` for none); an orbit entering one of its regions
    counts as walking ``n_max`` steps, its end state being the point the index gives."""
    steps = 0
    cause = FALL_NONE
    while steps < n_max:
        g = gamma if sigma == 0.0 else slope_draw(gamma, sigma, key, index, steps)
        a, b, t, f = stride_one(th, dth, g, mp, cfg, ws)
        if f != FALL_NONE:
            cause = f
            break
        th = a
        dth = b
        steps += 1
        k = captured(th, dth, steps, n_max, cap)
        if k >= 0:
            return n_max, cap.points[k, 0], cap.points[k, 1], FALL_NONE
    return steps, th, dth, cause


@njit(cache=True, nogil=True)
def count_range(th, dth, idx, gamma, sigma, key, n_max, mp, cfg, cap, o_s, o_th, o_dth, o_f, first, step, ws):
    """:func:`count_one` for the points ``first, first + step, ...`` (``idx``: the stream index of
    each; read only when ``sigma > 0``), with the workspace ``ws``."""
    for i in range(first, th.size, step):
        index = idx[i] if sigma != 0.0 else 0
        s, a, b, f = count_one(th[i], dth[i], gamma, sigma, key, index, n_max, mp, cfg, ws, cap)
        o_s[i] = s
        o_th[i] = a
        o_dth[i] = b
        o_f[i] = f


@njit(cache=True, nogil=True)
def count_serial(th, dth, idx, gamma, sigma, key, n_max, mp, cfg, cap, o_s, o_th, o_dth, o_f):
    """:func:`count_one` for every point, in the calling thread."""
    ws = np.zeros((WS_ROWS, WS_COLS))
    count_range(th, dth, idx, gamma, sigma, key, n_max, mp, cfg, cap, o_s, o_th, o_dth, o_f, 0, 1, ws)


@njit(cache=True, nogil=True, parallel=True)
def count_parallel(th, dth, idx, gamma, sigma, key, n_max, mp, cfg, cap, o_s, o_th, o_dth, o_f, nblocks):
    """:func:`count_serial` over numba threads."""
    # Points of the basin cost n_max strides and cluster in space: interleave the points over many
    # blocks so that every thread gets a fair share of them.
    for blk in prange(nblocks):
        ws = np.zeros((WS_ROWS, WS_COLS))
        count_range(
            th, dth, idx, gamma, sigma, key, n_max, mp, cfg, cap, o_s, o_th, o_dth, o_f, blk, nblocks, ws
        )


@njit(cache=True, nogil=True)
def orbit_kernel(th, dth, gamma, n, mp, cfg, out, out_t):
    """``n`` strides from ``(th, dth)``: the points into ``out`` (rows 0..k), the step times into
    ``out_t``; returns ``(k, cause)``, the strides taken and the cause of the fall that ended them."""
    ws = np.zeros((WS_ROWS, WS_COLS))
    out[0, 0] = th
    out[0, 1] = dth
    for k in range(n):
        a, b, t, f = stride_one(th, dth, gamma, mp, cfg, ws)
        out_t[k] = t
        if f != FALL_NONE:
            return k, f
        th = a
        dth = b
        out[k + 1, 0] = th
        out[k + 1, 1] = dth
    return n, FALL_NONE


def stride_points(z, gamma, mp, cfg):
    """:func:`stride_many` on points ``z`` (``(m, 2)``, or one point) at the kernel parameters ``mp``
    held fixed (so a slope can change without the feedback's target following it): ``(next, t,
    fall)``, the next points ``(m, 2)`` (NaN after a fall), the step times and the fall codes."""
    z = np.ascontiguousarray(np.asarray(z, dtype=float).reshape(-1, 2))
    o = [np.empty(len(z)), np.empty(len(z)), np.empty(len(z)), np.empty(len(z), dtype=np.int8)]
    stride_many(np.ascontiguousarray(z[:, 0]), np.ascontiguousarray(z[:, 1]), gamma, mp, cfg, *o)
    return np.stack([o[0], o[1]], axis=-1), o[2], o[3]
