"""The kernel of a push inside a step: the stance leg's rate changed at a time of the step."""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..integrate import FALL_BACKWARD, FALL_NONE, STOPPED, WS_COLS, WS_ROWS, integrate_state
from ..models.equations import falls_backward, impact, section_state

__all__ = ["pushed_strides"]


@njit(cache=True, nogil=True)
def pushed_strides(theta1, dtheta1, gamma, mp, cfg, t_push, deltas, out_th, out_dth, out_f):
    """From the point ``(theta1, theta1')`` of T(H): the stride with ``theta1'`` changed by each of
    ``deltas`` (rad per sqrt(l/g)) at time ``t_push`` of the step. Writes the next point of T(H)
    (NaN after a fall) and the cause (``FALL_NONE``: it stepped) per delta."""
    ws = np.zeros((WS_ROWS, WS_COLS))
    th1, v, y, w = section_state(theta1, dtheta1)
    a, b, c, d, t, cause = integrate_state(th1, v, y, w, gamma, mp, cfg, ws, 0.0, t_push)
    for i in range(deltas.size):
        out_th[i] = np.nan
        out_dth[i] = np.nan
        if cause != STOPPED:  # the step ended (or fell) before the push
            out_f[i] = cause if cause != FALL_NONE else -2
            continue
        b2 = b + deltas[i]
        if falls_backward(a, b2, gamma):
            out_f[i] = FALL_BACKWARD
            continue
        p, q, _, _, _, f = integrate_state(a, b2, c, d, gamma, mp, cfg, ws, t_push, np.inf)
        out_f[i] = f
        if f == FALL_NONE:
            u, z, _, _ = impact(p, q, gamma, mp)
            out_th[i] = u
            out_dth[i] = z
