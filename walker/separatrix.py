"""W^cs cap T(H) located numerically, and the saddle's branches for the stance phase portrait (Fig. 3).

W^cs cap T(H) is known exactly (:func:`walker.wcs`); :func:`bisect_separatrix` still locates it
independently, by bisection on the stride map's fall classification, so that a store records how
well the two agree.
"""

from __future__ import annotations

import numpy as np

from .integrate import FALL_BACKWARD
from .model import wcs
from .stride import stride

__all__ = ["bisect_separatrix", "saddle_branches", "BRANCHES"]

BRANCHES = ("ws+", "ws-", "wu+", "wu-")


def bisect_separatrix(theta1, gamma, *, tol=1e-12, settings=None, max_iter=200):
    """theta1' where walker's classification switches from "falls backward" to "passes the saddle".

    For each ``theta1 > gamma`` the bracket is ``[1.5 w, 0.5 w]`` with ``w = walker.wcs(theta1,
    gamma)`` (< 0): the slower end falls backward (``FALL_BACKWARD``), the faster end does not.
    Vectorized bisection until the bracket is shorter than ``tol``; returns the midpoints (NaN where
    the bracket did not hold).
    """
    th = np.asarray(theta1, dtype=float)
    w = wcs(th, gamma)
    fast, slow = 1.5 * w, 0.5 * w  # fast: more negative theta1', passes over the saddle

    def backward(d):
        return stride(th, d, gamma, settings=settings)[3] == FALL_BACKWARD

    ok = backward(slow) & ~backward(fast)
    for _ in range(max_iter):
        if np.all(np.abs(slow - fast) <= tol):
            break
        mid = 0.5 * (slow + fast)
        b = backward(mid)
        slow = np.where(b, mid, slow)
        fast = np.where(b, fast, mid)
    return np.where(ok, 0.5 * (slow + fast), np.nan)


def saddle_branches(gamma, n, span):
    """W^s and W^u of the stance saddle ``(gamma, 0)`` (energy level E = 1), from the saddle outwards.

    Returns ``(theta1, dtheta1)`` arrays of shape ``(4, n)`` in the order of :data:`BRANCHES`:
    ``ws+`` (theta1 > gamma, theta1' = -2 sin((theta1 - gamma)/2)), ``ws-`` (theta1 < gamma, same
    formula), ``wu+``, ``wu-`` (theta1' = +2 sin((theta1 - gamma)/2)), each over ``|theta1 - gamma| <= span``.
    """
    s = np.linspace(0.0, float(span), int(n))
    sign_side = np.array([1.0, -1.0, 1.0, -1.0])[:, None]
    sign_w = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
    x = sign_side * s[None, :]
    return gamma + x, sign_w * 2.0 * np.sin(0.5 * x)
