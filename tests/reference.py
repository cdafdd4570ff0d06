"""Independent reference for U and S: scipy's ``solve_ivp`` (DOP853) at tight tolerances.

Nothing here calls the walker's integrator, right-hand side or jump: the equations are written
again from the paper (eq. 2 solved for the accelerations, eq. 6 for the jump) so that a shared
mistake cannot make the kernel and the reference agree. Only the backward-fall decision at
``t = 0`` (exact, from the conserved stance energy) is shared with the kernel, on purpose: it is
the definition of that cause code, not a numerical result.

Events are continuous functions of the state. A step is integrated in two phases:

1. from T(H) until the stance leg passes the slope normal (``theta1 = 0``, terminal, downward):
   no heelstrike is admissible there (condition ``theta1 < 0``), so scuffing near mid-stance and
   the ``t = 0`` point (already on ``2 theta1 - theta2 = 0``) can never be reported;
2. from there with ``max_step`` bounded, until the hip hits the ground (terminal event
   ``theta1 + pi/2``). The heelstrike function ``g = 2 theta1 - theta2`` and its rate
   ``g' = 2 theta1' - theta2'`` are NON-terminal events; the zeros of ``g'`` are the extrema of
   ``g``, so together with the integrator's steps they cut the interval into pieces on which ``g``
   is monotonic. The first piece where ``g`` goes from ``> 0`` to ``<= 0`` holds the heelstrike
   (root by ``brentq`` on the dense output): a grazing contact, ``g`` rising just above zero and
   falling back inside a single integrator step, is not missed. (scipy's own event search only
   compares signs at the step ends: at ``max_step = 0.01`` it misses a graze with a peak of ~1e-7,
   see ``test_stride.py::test_tiny_graze_kernel_and_reference_agree_scipy_events_miss_it``.)
   A piece where ``g`` goes up through zero is the swing foot touching the slope moving away
   (``FALL_CONTACT_AWAY`` if no heelstrike follows).

Codes are the walker's (``walker.FALL_*``) with the same meanings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from walker import (
    FALL_BACKWARD,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
)
from walker.models.equations import falls_backward

RTOL = 1e-12
ATOL = 1e-12
MAX_STEP = 0.01
T_MAX = 60.0


def paper_rhs(t, s, gamma):
    """Paper eqs. (1)-(2): ``theta1'' = sin(theta1 - gamma)`` and
    ``theta2'' = (1 - cos theta2) theta1'' + theta1'^2 sin theta2 - sin(theta2 - theta1 + gamma)``."""
    th1, d1, th2, d2 = s
    dd1 = math.sin(th1 - gamma)
    dd2 = (1.0 - math.cos(th2)) * dd1 + d1 * d1 * math.sin(th2) - math.sin(th2 - th1 + gamma)
    return [d1, dd1, d2, dd2]


def paper_jump(theta1, dtheta1):
    """Paper eq. (6): post-impact state from the pre-impact stance angle and rate."""
    c = math.cos(2.0 * theta1)
    return np.array([-theta1, c * dtheta1, -2.0 * theta1, c * (1.0 - c) * dtheta1])


def post_impact(theta1, dtheta1):
    """Full state of a point of T(H): ``theta2 = 2 theta1``, ``theta2' = (1 - cos 2 theta1) theta1'``."""
    return np.array([theta1, dtheta1, 2.0 * theta1, (1.0 - math.cos(2.0 * theta1)) * dtheta1])


@dataclass
class RefStep:
    """One reference step: pre-impact ``state`` (or the state where the fall was decided; NaN at
    ``t = 0``), ``time``, ``cause`` code, and ``margin``: how close this step came to changing its
    outcome: the smallest of the distance to W^cs at the start (in theta1'), |2 theta1' - theta2'|,
    |theta1| and |theta1 + pi/2| at the heelstrike, |g| where the admissible part starts
    (theta1 = 0) and where it ends, and |g| at its extrema."""

    state: np.ndarray
    time: float
    cause: int
    margin: float


def _phase1_events(gamma):
    def mid(t, s, gamma):
        return s[0]

    mid.terminal = True
    mid.direction = -1

    def turn(t, s, gamma):
        # theta1' turning positive (the leg falling back): only possible next to W^s.
        return s[1]

    turn.terminal = True
    turn.direction = 1
    return [mid, turn]


def _phase2_events():
    def slope(t, s, gamma):
        # g' = 2 theta1' - theta2': its zeros are the extrema of g, so a contact that rises above
        # zero and falls back inside one integrator step is still seen (g is monotonic between
        # consecutive zeros of g', and sampled at both ends).
        return 2.0 * s[1] - s[3]

    slope.terminal = False
    slope.direction = 0

    def contact(t, s, gamma):
        return 2.0 * s[0] - s[2]

    contact.terminal = False
    contact.direction = 0

    def hip(t, s, gamma):
        return s[0] + 0.5 * math.pi

    hip.terminal = True
    hip.direction = -1
    return [slope, contact, hip]


def ref_heelstrike(theta1, dtheta1, gamma, *, t_max=T_MAX, max_step=MAX_STEP, rtol=RTOL, atol=ATOL):
    """Reference flow U from the point ``(theta1, theta1')`` of T(H): a :class:`RefStep`."""
    nan4 = np.full(4, np.nan)
    if not (math.isfinite(theta1) and math.isfinite(dtheta1)) or theta1 <= 0.0:
        return RefStep(nan4, 0.0, FALL_INVALID, math.inf)
    e_gap = abs(abs(dtheta1) - 2.0 * math.sin(0.5 * abs(theta1 - gamma)))
    if falls_backward(theta1, dtheta1, gamma):
        return RefStep(nan4, 0.0, FALL_BACKWARD, e_gap)
    s0 = post_impact(theta1, dtheta1)
    # Phase 1 needs no bound on the step: no event there can be grazed.
    r1 = solve_ivp(
        paper_rhs,
        (0.0, t_max),
        s0,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        events=_phase1_events(gamma),
        args=(gamma,),
    )
    if r1.t_events[1].size:
        return RefStep(r1.y_events[1][0], float(r1.t_events[1][0]), FALL_BACKWARD, e_gap)
    if not r1.t_events[0].size:
        return RefStep(r1.y[:, -1], float(r1.t[-1]), FALL_TIMEOUT, e_gap)
    t1 = float(r1.t_events[0][0])
    s1 = r1.y_events[0][0].copy()
    s1[0] = 0.0
    r2 = solve_ivp(
        paper_rhs,
        (t1, t_max),
        s1,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        max_step=max_step,
        events=_phase2_events(),
        args=(gamma,),
        dense_output=True,
    )
    t_ext, t_g, t_hip = r2.t_events
    end = float(t_hip[0]) if t_hip.size else float(r2.t[-1])
    # Nodes: every integrator step, every extremum of g and every sign change scipy saw. Between
    # two nodes g is monotonic, so a sign change of g at the nodes brackets each crossing.
    nodes = np.unique(np.concatenate([r2.t, t_ext, t_g, [end]]))
    nodes = nodes[nodes <= end]

    def gfun(t):
        y = r2.sol(t)
        return 2.0 * y[0] - y[2]

    gn = np.array([gfun(t) for t in nodes])
    gn[0] = 2.0 * s1[0] - s1[2]
    margin = min(e_gap, abs(gn[0]))
    touched = False
    for i in range(nodes.size - 1):
        ga, gb = gn[i], gn[i + 1]
        if ga > 0.0 and gb <= 0.0:
            t_hs = nodes[i + 1] if gb == 0.0 else brentq(gfun, nodes[i], nodes[i + 1], xtol=1e-15, rtol=1e-15)
            s_hs = r2.sol(t_hs)
            margin = min(margin, abs(2.0 * s_hs[1] - s_hs[3]), abs(s_hs[0]), abs(s_hs[0] + 0.5 * math.pi))
            return RefStep(s_hs, float(t_hs), FALL_NONE, min(margin, _extrema_margin(t_ext, gfun, t_hs)))
        if ga <= 0.0 and gb > 0.0:
            touched = True
    margin = min(margin, _extrema_margin(t_ext, gfun, end), abs(gn[-1]))
    if t_hip.size:
        cause = FALL_CONTACT_AWAY if touched else FALL_HIP_GROUND
        return RefStep(r2.y_events[2][0], end, cause, margin)
    return RefStep(r2.y[:, -1], end, FALL_TIMEOUT, margin)


def _extrema_margin(t_ext, gfun, t_end):
    """Smallest |g| at the extrema of g before ``t_end``: how near a contact came to appearing or
    vanishing."""
    t_ext = t_ext[t_ext < t_end]
    if t_ext.size == 0:
        return math.inf
    return float(min(abs(gfun(t)) for t in t_ext))


def ref_stride(theta1, dtheta1, gamma, **kw):
    """Reference S = T o U: ``(theta1_next, dtheta1_next, step_time, cause)`` (NaN where it fell)."""
    st = ref_heelstrike(theta1, dtheta1, gamma, **kw)
    if st.cause != FALL_NONE:
        return math.nan, math.nan, st.time, st.cause
    nxt = paper_jump(st.state[0], st.state[1])
    return float(nxt[0]), float(nxt[1]), st.time, st.cause


def ref_count_steps(theta1, dtheta1, gamma, n_max, **kw):
    """Reference step count: ``(steps, theta1_end, dtheta1_end, cause, margin)``, ``margin`` the
    smallest :attr:`RefStep.margin` along the orbit (how near it came to a boundary of D)."""
    th, dth = float(theta1), float(dtheta1)
    margin = math.inf
    for k in range(n_max):
        st = ref_heelstrike(th, dth, gamma, **kw)
        margin = min(margin, st.margin)
        if st.cause != FALL_NONE:
            return k, th, dth, st.cause, margin
        nxt = paper_jump(st.state[0], st.state[1])
        th, dth = float(nxt[0]), float(nxt[1])
    return n_max, th, dth, FALL_NONE, margin


def ref_stride_many(theta1, dtheta1, gamma, **kw):
    """:func:`ref_stride` over 1-D arrays: four arrays."""
    out = np.array(
        [ref_stride(float(a), float(b), gamma, **kw) for a, b in zip(theta1, dtheta1, strict=True)]
    )
    if out.size == 0:
        return np.empty(0), np.empty(0), np.empty(0), np.empty(0, dtype=int)
    return out[:, 0], out[:, 1], out[:, 2], out[:, 3].astype(int)
