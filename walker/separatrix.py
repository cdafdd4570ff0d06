"""W^cs cap T(H) located numerically, and the saddle's branches for the stance phase portrait (Fig. 3).

W^cs cap T(H) is known exactly (:func:`walker.wcs`); :func:`bisect_separatrix` still locates it
independently, by bisection on the stride map's fall classification, so that a store records how
well the two agree.
"""

from __future__ import annotations

import numpy as np

from .integrate import FALL_BACKWARD
from .model import wcs
from .stride import _check_gamma, heelstrike, stride

__all__ = ["bisect_separatrix", "saddle_branches", "stance_orbits", "gait_arc", "BRANCHES", "ORBIT_LEVELS"]

BRANCHES = ("ws+", "ws-", "wu+", "wu-")


def bisect_separatrix(theta1, gamma, *, tol=1e-12, settings=None, max_iter=200, model=None):
    """theta1' where walker's classification switches from "falls backward" to "passes the saddle".

    For each ``theta1 > gamma`` the bracket is ``[1.5 w, 0.5 w]`` with ``w = walker.wcs(theta1,
    gamma)`` (< 0): the slower end falls backward (``FALL_BACKWARD``), the faster end does not.
    Vectorized bisection until the bracket is shorter than ``tol``; returns the midpoints (NaN where
    the bracket did not hold). ``model``: a :class:`walker.models.Model` (None: the paper's model);
    the stance equation, and so W^cs, is the same for every model, but the strides are the model's.
    """
    th = np.asarray(theta1, dtype=float)
    w = wcs(th, gamma)
    fast, slow = 1.5 * w, 0.5 * w  # fast: more negative theta1', passes over the saddle

    def backward(d):
        return stride(th, d, gamma, settings=settings, model=model)[3] == FALL_BACKWARD

    ok = backward(slow) & ~backward(fast)
    for _ in range(max_iter):
        if np.all(np.abs(slow - fast) <= tol):
            break
        mid = 0.5 * (slow + fast)
        b = backward(mid)
        slow = np.where(b, mid, slow)
        fast = np.where(b, fast, mid)
    return np.where(ok, 0.5 * (slow + fast), np.nan)


def saddle_branches(gamma, n, span, *, model=None):
    """W^s and W^u of the stance saddle ``(gamma, 0)`` (energy level E = 1), from the saddle outwards;
    the same for every model in ``walker.models`` (their stance equation is the paper's: ``model`` is
    only checked, and the slope against its range).

    Returns ``(theta1, dtheta1)`` arrays of shape ``(4, n)`` in the order of :data:`BRANCHES`:
    ``ws+`` (theta1 > gamma, theta1' = -2 sin((theta1 - gamma)/2)), ``ws-`` (theta1 < gamma, same
    formula), ``wu+``, ``wu-`` (theta1' = +2 sin((theta1 - gamma)/2)), each over ``|theta1 - gamma| <= span``.
    """
    _check_gamma(gamma, model)
    s = np.linspace(0.0, float(span), int(n))
    sign_side = np.array([1.0, -1.0, 1.0, -1.0])[:, None]
    sign_w = np.array([-1.0, -1.0, 1.0, 1.0])[:, None]
    x = sign_side * s[None, :]
    return gamma + x, sign_w * 2.0 * np.sin(0.5 * x)


# Energy levels E - 1 of the stance orbits drawn around the saddle (Fig. 3): both sides of E = 1.
ORBIT_LEVELS = (-0.12, -0.06, -0.025, -0.008, 0.008, 0.025, 0.06, 0.12)


def stance_orbits(gamma, n, span, levels=ORBIT_LEVELS, *, model=None):
    """Stance orbits of ``theta1'' = sin(theta1 - gamma)`` at energies ``E = 1 + level``
    (``E = theta1'^2/2 + cos(theta1 - gamma)``, conserved): for each level its two branches
    ``theta1' = +-sqrt(2 (E - cos(theta1 - gamma)))`` over ``|theta1 - gamma| <= span``.

    Returns ``(theta1, dtheta1)`` of shape ``(2 len(levels), n)`` (rad, rad per sqrt(l/g)): rows
    ``2k`` (theta1' > 0) and ``2k + 1`` (theta1' < 0) of level ``k``, NaN where the level does not reach
    (``E < cos(theta1 - gamma)``: the pendulum turns back before it). The stance equation is every
    model's: ``model`` is only checked, with the slope.
    """
    _check_gamma(gamma, model)
    x = np.linspace(-float(span), float(span), int(n))
    th = np.broadcast_to(gamma + x, (2 * len(levels), x.size)).copy()
    out = np.empty_like(th)
    for k, level in enumerate(levels):
        r = 2.0 * ((1.0 + level) - np.cos(x))
        root = np.where(r >= 0.0, np.sqrt(np.maximum(r, 0.0)), np.nan)
        out[2 * k], out[2 * k + 1] = root, -root
    return th, out


def gait_arc(theta1, dtheta1, gamma, n, *, settings=None, model=None):
    """One walking motion from the point ``(theta1, theta1')`` of T(H): the stance arc of U from it to
    the first admissible heelstrike, along its energy level, and the heelstrike (pre-impact) point.

    Returns ``(arc_theta1, arc_dtheta1, pre)``: ``n`` points of the arc from the start to the
    pre-impact state (theta1 decreasing, theta1' < 0), and ``pre = (theta1-, theta1'-)`` on H (NaN
    everywhere if the walker falls instead). The jump T maps ``pre`` back to T(H)
    (:func:`walker.jump`); for a period-1 gait it lands on the start again. ``model``: a
    :class:`walker.models.Model` (None: the paper's model): its swing decides the heelstrike; the
    stance arc is the same for every model.
    """
    th0, d0 = np.array([theta1]), np.array([dtheta1])
    state, _, fall = heelstrike(th0, d0, gamma, settings=settings, model=model)
    if int(fall[0]) != 0:
        nan = np.full(int(n), np.nan)
        return nan, nan.copy(), (np.nan, np.nan)
    pre = (float(state[0, 0]), float(state[0, 1]))
    energy = 0.5 * dtheta1 * dtheta1 + np.cos(theta1 - gamma)
    th = np.linspace(float(theta1), pre[0], int(n))
    dth = -np.sqrt(np.maximum(2.0 * (energy - np.cos(th - gamma)), 0.0))
    dth[0], dth[-1] = dtheta1, pre[1]  # the ends exactly
    return th, dth, pre
