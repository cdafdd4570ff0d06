"""The paper's linearized analysis of the backward flow U^-1 near the saddle (gamma, 0, 0, 0).

Section "Deformation of T^-1(D) by U^-1" of the paper: linearized around the upright saddle the stance
leg is an inverted pendulum and the swing leg a normal pendulum::

    theta1(t) = gamma + C1 exp(t) + C2 exp(-t)                   (eq. approx_saddle)
    theta2(t) - (theta1(t) - gamma)/2 = K cos(t + phi)          (eq. approx_pendulum)

A pre-impact point ``Theta(0)`` of H (``theta2 = 2 theta1``, ``theta2'`` free) is carried backward by
a time ``Delta > 0`` to a point ``Theta(-Delta)`` of T(H); the five unknowns ``Delta, phi, K,
theta1(-Delta), theta1'(-Delta)`` solve eqs. (theta1_D)-(Kcos0). :func:`solve` reduces them to one
scalar equation in ``Delta`` and picks the physically relevant root; :func:`segment_pq` and
:func:`along_segment` give the paper's segment PQ and the curves of its Figs. 10-12;
:func:`nonlinear_check` measures how good the linearization is against the true flow.

**Models.** The linearization is the paper's model's: with a hip spring (``walker.models.controlled``,
``k > 0``) the swing leg is a pendulum of another frequency and eq. (approx_pendulum) no longer
holds, so :func:`solve`, :func:`segment_pq` and :func:`along_segment` take no model. Only
:func:`nonlinear_check` does (``model=``): it takes the true step of the model given, so its errors
then also measure how far that model's flow is from the paper's (a push-off acts after heelstrike
and changes nothing here; a hip spring does).

Units: angles in radians, rates in rad per unit time, times in units of sqrt(l/g), as in
:mod:`walker.model`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import _checks
from ._checks import gamma as _check_gamma

__all__ = [
    "LinearizedSolution",
    "DELTA_MAX",
    "DELTA_SCAN",
    "PQ_SLOPE",
    "PQ_INTERCEPT",
    "PQ_THETA1",
    "PQ_GAMMA",
    "c1_c2",
    "from_c1_c2",
    "solve",
    "residuals",
    "segment_pq",
    "along_segment",
    "BRANCH_JUMP",
    "nonlinear_check",
]

#: Largest step duration searched for a root (time units). exp(30) ~ 1e13: beyond it the
#: linearization (and double precision in C2 exp(Delta)) is meaningless anyway.
DELTA_MAX = 30.0
#: Spacing of the sign-change scan in Delta. The scalar equation oscillates with period 2 pi, so its
#: roots are ~pi apart except at a fold, where two roots merge; the scan resolves roots 0.005 apart.
DELTA_SCAN = 0.005

#: The paper's segment PQ (gamma = 0.011): theta1' = 0.86 theta1 - 0.037, -0.364 < theta1 < -0.199.
PQ_SLOPE = 0.86
PQ_INTERCEPT = -0.037
PQ_THETA1 = (-0.364, -0.199)
PQ_GAMMA = 0.011


class LinearizedSolution(NamedTuple):
    """Solution of eqs. (theta1_D)-(Kcos0); arrays of the broadcast shape of (C1, C2), NaN where no
    admissible root exists in ``0 < Delta <= delta_max``.

    ``delta``: step duration (time units); ``phi``: swing-leg phase (rad, *unwrapped*:
    ``phi = Delta + atan2(b, a)``, so it grows without bound as C2 -> 0); ``K``: swing amplitude
    (rad, >= 0); ``theta1_start``, ``dtheta1_start``: ``theta1(-Delta)``, ``theta1'(-Delta)`` (the
    post-impact point of T(H) reached backward); ``d``: its distance to E^cu
    (``theta1 - gamma = theta1'``) in the section plane, ``sqrt(2) C2 exp(Delta)``; ``ratio``: the
    left-hand side of eq. (dt_D_div_dt), ``-theta1'(-Delta) / (theta1(-Delta) + gamma/3)``.
    """

    delta: np.ndarray
    phi: np.ndarray
    K: np.ndarray
    theta1_start: np.ndarray
    dtheta1_start: np.ndarray
    d: np.ndarray
    ratio: np.ndarray


def c1_c2(theta1, dtheta1, gamma):
    """Integration constants of the stance leg, eq. (c1_c2).

    ``theta1``, ``dtheta1``: the state at t = 0 (here the pre-impact point of H), arrays broadcast.
    Returns ``(C1, C2)`` (rad): ``C1 = (theta1 - gamma + theta1')/2`` (component along E^cu),
    ``C2 = (theta1 - gamma - theta1')/2`` (along E^cs; ``sqrt(2) |C2|`` is the distance to E^cu).
    """
    theta1 = np.asarray(theta1, dtype=float)
    dtheta1 = np.asarray(dtheta1, dtype=float)
    x = theta1 - float(gamma)
    return 0.5 * (x + dtheta1), 0.5 * (x - dtheta1)


def from_c1_c2(C1, C2, gamma):
    """Inverse of :func:`c1_c2`: returns ``(theta1, theta1') = (gamma + C1 + C2, C1 - C2)``."""
    C1 = np.asarray(C1, dtype=float)
    C2 = np.asarray(C2, dtype=float)
    return float(gamma) + C1 + C2, C1 - C2


def _terms(delta, C1, C2, gamma):
    """theta1(-Delta), theta1'(-Delta) and the right-hand sides a, b, c of eqs. (KcosDelta)-(Kcos0)."""
    em, ep = np.exp(-delta), np.exp(delta)
    th = C1 * em + C2 * ep + gamma
    dth = C1 * em - C2 * ep
    a = 1.5 * th + 0.5 * gamma
    b = -dth * (0.5 - np.cos(2.0 * th))
    c = 1.5 * (C1 + C2 + 4.0 * gamma / 3.0)
    return th, dth, a, b, c


def _scalar(delta, C1, C2, gamma):
    # K cos(phi) = K cos((phi - Delta) + Delta) = a cos(Delta) - b sin(Delta) must equal c.
    _, _, a, b, c = _terms(delta, C1, C2, gamma)
    return a * np.cos(delta) - b * np.sin(delta) - c


# C exp(Delta) overflows only where |C| exp(delta_max) passes the float range (|C| beyond about
# 1e295 at the default delta_max of 30; beyond 1e4 at the largest allowed, 700), far outside the
# section: the scan's inf and NaN values there bracket no root (numpy's comparisons), so such a
# point gets NaN or a root found before the overflow, as before, but no RuntimeWarning.
@np.errstate(over="ignore", invalid="ignore")
def _solve_one(C1, C2, gamma, delta_max, scan):
    nan = (math.nan,) * 7
    if not (math.isfinite(C1) and math.isfinite(C2)):
        return nan
    grid = np.arange(scan, delta_max + 0.5 * scan, scan)
    f = _scalar(grid, C1, C2, gamma)
    th = _terms(grid, C1, C2, gamma)[0]
    # A bracket must have theta1(-Delta) > 0 at its right end at least (condition start_3); the
    # root found is checked again below, since theta1(-Delta) may change sign inside the bracket.
    cand = np.nonzero((np.sign(f[:-1]) != np.sign(f[1:])) & (th[1:] > 0))[0]
    from scipy.optimize import brentq  # imported when needed: see walker.terrain.slopes

    for i in cand:
        lo, hi = grid[i], grid[i + 1]
        if f[i] == 0.0:
            r = lo
        else:
            r = brentq(_scalar, lo, hi, args=(C1, C2, gamma), xtol=1e-15, rtol=4 * np.finfo(float).eps)
        th_r, dth_r, a, b, _ = _terms(r, C1, C2, gamma)
        if th_r <= 0.0:
            continue
        K = math.hypot(a, b)
        phi = r + math.atan2(b, a)
        d = math.sqrt(2.0) * C2 * math.exp(r)
        ratio = -dth_r / (th_r + gamma / 3.0)
        return r, phi, K, th_r, dth_r, d, ratio
    return nan


def solve(C1, C2, gamma, *, delta_max=DELTA_MAX, scan=DELTA_SCAN):
    """Solve the linearized system (theta1_D)-(Kcos0) for each (C1, C2).

    **Reduction.** With ``a = 3 theta1(-Delta)/2 + gamma/2``, ``b = -theta1'(-Delta) (1/2 - cos 2
    theta1(-Delta))`` (both functions of Delta through eqs. theta1_D, dtheta1_D) and ``c = 3/2 (C1 +
    C2 + 4 gamma/3)``, eqs. (KcosDelta, KsinDelta) read ``K cos(phi - Delta) = a``, ``K sin(phi -
    Delta) = b``, so eq. (Kcos0) becomes the scalar equation ``a cos Delta - b sin Delta = c`` and then
    ``K = sqrt(a^2 + b^2)``, ``phi = Delta + atan2(b, a)``.

    **Root choice.** The scalar equation has infinitely many roots (it oscillates with period 2 pi
    and growing amplitude); each is a backward trajectory reaching T(H). The physical one is the
    *first* time the backward flow reaches T(H) with ``theta1(-Delta) > 0`` (condition start_3):
    the smallest root in ``0 < Delta <= delta_max``, found by a sign-change scan of spacing ``scan``
    refined with Brent's method. ``Delta = 0`` is always a (trivial) root -- Theta(0) itself satisfies
    theta2 = 2 theta1 -- and is excluded by starting the scan at ``Delta = scan``. Since
    ``theta1(-Delta) > 0`` gives ``a > 0``, ``phi - Delta`` lies in (-pi/2, pi/2). Where the branch
    of smallest roots folds (two roots merge and vanish: the "singularity" of the paper near
    C2 ~ 0.004 on PQ) the returned root jumps to the next branch, Delta larger by about pi; see
    ``on_branch`` of :func:`along_segment`. The scan assumes roots more than ``scan`` apart: two
    roots within ``scan`` of each other (just before a fold) may be skipped as a pair.

    **Arguments**: ``C1``, ``C2`` (rad, broadcast arrays or scalars), ``gamma`` (slope, rad).
    **Returns** a :class:`LinearizedSolution` (floats for scalar input), NaN where no root exists
    (and where C1 or C2 is NaN). Raises ``ValueError`` for a slope outside (0, 0.1) or ``delta_max``,
    ``scan`` not positive finite numbers with ``scan <= delta_max``.
    """
    g = _check_gamma(gamma)
    dm, sc = _checks.real("delta_max", delta_max), _checks.real("scan", scan)
    if not (math.isfinite(dm) and math.isfinite(sc) and 0.0 < sc <= dm <= 700.0 and dm / sc <= 1e6):
        raise ValueError(
            "need finite 0 < scan <= delta_max <= 700 (exp(Delta) overflows beyond) with at most 1e6 scan "
            f"points, got scan={scan!r}, delta_max={delta_max!r}"
        )
    C1b, C2b = np.broadcast_arrays(np.asarray(C1, dtype=float), np.asarray(C2, dtype=float))
    shape = C1b.shape
    out = np.full((7,) + shape, np.nan)
    for idx in np.ndindex(shape):
        out[(slice(None),) + idx] = _solve_one(
            float(C1b[idx]), float(C2b[idx]), g, float(delta_max), float(scan)
        )
    if shape == ():
        return LinearizedSolution(*(float(v) for v in out))
    return LinearizedSolution(*out)


def residuals(C1, C2, gamma, sol):
    """Residuals of the five original equations (theta1_D), (dtheta1_D), (KcosDelta), (KsinDelta),
    (Kcos0) at a :class:`LinearizedSolution`; returns an array of shape ``(5,) + shape`` (rad or
    rad per unit time, NaN where ``sol`` is NaN)."""
    C1 = np.asarray(C1, dtype=float)
    C2 = np.asarray(C2, dtype=float)
    g = float(gamma)
    D, phi, K = np.asarray(sol.delta), np.asarray(sol.phi), np.asarray(sol.K)
    th, dth = np.asarray(sol.theta1_start), np.asarray(sol.dtheta1_start)
    return np.stack(
        np.broadcast_arrays(
            th - (C1 * np.exp(-D) + C2 * np.exp(D) + g),
            dth - (C1 * np.exp(-D) - C2 * np.exp(D)),
            K * np.cos(phi - D) - (1.5 * th + 0.5 * g),
            K * np.sin(phi - D) + dth * (0.5 - np.cos(2.0 * th)),
            K * np.cos(phi) - 1.5 * (C1 + C2 + 4.0 * g / 3.0),
        )
    )


def segment_pq(gamma=PQ_GAMMA, n=201, *, reading="swapped"):
    """Points of the paper's segment PQ as pre-impact coordinates ``(theta1-, theta1'-)`` of H.

    The paper gives PQ as ``theta1' = 0.86 theta1 - 0.037``, ``-0.364 < theta1 < -0.199``, "within
    T^-1(D)" (its Fig. 9 draws T^-1(D) with the post-impact rate theta1'+ = theta1'- cos 2 theta1-)
    at gamma = 0.011, and on it ``C1 = -0.2 + 13.3 C2``, ``0.0038 < C2 < 0.075`` (``-0.45 < C1 <
    -0.22``), the curves of Figs. 10-12 starting at C2 ~ 0.004 "due to a singularity". Read
    literally these are inconsistent. Three readings of the line ``y = 0.86 x - 0.037``,
    ``-0.364 < x < -0.199`` (evidence printed by ``benchmarks/linearized_check.py``, T^-1(D)
    computed with :func:`walker.count_steps` on T of the points):

    * ``"swapped"`` (default): ``x = theta1'+``, ``y = theta1-`` (the symbols of the line swapped).
      The whole segment lies inside T^-1(D) (2001 of 2001 points); ``-0.418 < C1 < -0.218`` (paper
      -0.45..-0.22); C2 runs from 0.057 down to -0.0008, i.e. to E^cu, and the branch of
      :func:`solve` folds at C2 = 0.0048 -- the paper's curves "begin at around 0.004". On the
      branch every claim of the paper holds: pi/2 < phi < 3 pi/2 (2.28..3.71), the ratio of eq.
      (dt_D_div_dt) is 0.980..1.134 (paper 0.95..1.16), K is minimal at phi = 3.25 ~ pi, d is
      U-shaped with its minimum at C2 = 0.0064. Not reproduced: the upper bound C2 < 0.075
      (here 0.057) and the relation ``C1 = -0.2 + 13.3 C2`` (here C1 ~ -0.233 - 3.44 C2).
    * ``"post"``: ``x = theta1-``, ``y = theta1'+``. Inside T^-1(D) for ``-0.354 < theta1- <
      -0.183`` (94 % of PQ, the P end just outside); ``-0.422 < C1 < -0.218``, ``0.0079 < C2 <
      0.047``: the segment stops before the fold, so phi < pi, K and d are monotone on it.
    * ``"pre"``: ``x = theta1-``, ``y = theta1'-`` (literal). It reproduces the paper's relation
      ``C1 = -0.2 + 13.3 C2`` exactly (``C1 = 0.93 theta1 - 0.024``, ``C2 = 0.07 theta1 + 0.013``),
      so that relation was computed from the literal line, but gives ``C2 < 0`` (-0.0125..-0.0009:
      below the saddle's energy, linearized excess ``-2 C1 C2 < 0``) and lies inside T^-1(D) only
      for ``-0.2096 < theta1- < -0.151``, 6.5 % of PQ.

    **Arguments**: ``gamma``: must be the paper's 0.011 (the line is only defined there); ``n``:
    number of points, endpoints included, uniform in x. **Returns** ``(theta1_h, dtheta1_h)``
    (rad, rad per unit time), arrays of length n, from the P end x = -0.364 to x = -0.199.
    """
    if not abs(_checks.real("gamma", gamma) - PQ_GAMMA) <= 1e-12:
        raise ValueError(f"the paper defines PQ only at gamma = {PQ_GAMMA}, got {gamma!r}")
    n = _checks.integer("n", n, 2)
    x = np.linspace(PQ_THETA1[0], PQ_THETA1[1], int(n))
    y = PQ_SLOPE * x + PQ_INTERCEPT
    if reading == "swapped":
        return y, x / np.cos(2.0 * y)
    if reading == "post":
        return x, y / np.cos(2.0 * x)
    if reading == "pre":
        return x, y
    raise ValueError(f"reading must be 'swapped', 'post' or 'pre', got {reading!r}")


#: A jump of the returned Delta between neighbouring points larger than this (time units) means the
#: smallest root left the branch (roots of the scalar equation lie ~pi apart).
BRANCH_JUMP = 1.0


def along_segment(gamma=PQ_GAMMA, n=201, *, reading="swapped"):
    """The linearized solution along PQ (the data of the paper's Figs. 10-12).

    **Returns** a dict of arrays of length n, ordered as :func:`segment_pq`: ``theta1_h``,
    ``dtheta1_h`` (the point of PQ in H, pre-impact), ``C1``, ``C2`` (eq. c1_c2 there), the fields
    of :class:`LinearizedSolution` -- ``delta``, ``phi``, ``K``, ``theta1_start``,
    ``dtheta1_start`` (P'Q' = U^-1(PQ) on T(H)), ``d``, ``ratio`` -- and ``on_branch`` (bool): the
    point belongs to the branch continued from the large-C2 end, i.e. it comes before the first
    jump of Delta by more than ``BRANCH_JUMP`` (past the fold the smallest root belongs to another
    branch, with Delta larger by ~pi; the paper's curves stop there).
    """
    th, dth = segment_pq(gamma, n, reading=reading)
    C1, C2 = c1_c2(th, dth, gamma)
    sol = solve(C1, C2, gamma)
    out = {"theta1_h": th, "dtheta1_h": dth, "C1": C1, "C2": C2}
    out.update(sol._asdict())
    order = np.argsort(-C2, kind="stable")
    delta = sol.delta[order]
    bad = ~np.isfinite(delta)
    bad[1:] |= np.abs(np.diff(delta)) > BRANCH_JUMP
    on = np.logical_not(np.logical_or.accumulate(bad))
    out["on_branch"] = np.empty(n, dtype=bool)
    out["on_branch"][order] = on
    return out


def nonlinear_check(
    theta1_start, dtheta1_start, delta, theta1_h, dtheta1_h, gamma, *, settings=None, model=None
):
    """Compare the linearized U^-1 with the true (nonlinear) flow.

    From each linearized start point ``(theta1_start, dtheta1_start)`` of T(H) the true step is taken
    with :func:`walker.heelstrike`; returned is a dict of arrays: ``step_time`` (true duration, time
    units), ``delta_error`` (``step_time - delta``), ``theta1_end``, ``dtheta1_end`` (true
    pre-impact point), ``end_error`` (Euclidean distance in (theta1, theta1') between the true
    pre-impact point and the PQ point ``(theta1_h, dtheta1_h)`` the linearization aimed at, rad) and
    ``fall`` (cause code, 0 = stepped). Entries with NaN start points are NaN (fall = -1).
    ``model``: a :class:`walker.models.Model` (None: the paper's model, the one linearized) whose
    true step is taken (module docstring).
    """
    from .stride import heelstrike

    th0 = np.asarray(theta1_start, dtype=float)
    d0 = np.asarray(dtheta1_start, dtype=float)
    ok = np.isfinite(th0) & np.isfinite(d0) & (th0 > 0)
    step_time = np.full(th0.shape, np.nan)
    th_end = np.full(th0.shape, np.nan)
    d_end = np.full(th0.shape, np.nan)
    fall = np.full(th0.shape, -1, dtype=np.int16)
    if np.any(ok):
        state, t, f = heelstrike(th0[ok], d0[ok], gamma, settings=settings, model=model)
        stepped = f == 0
        step_time[ok] = np.where(stepped, t, np.nan)
        th_end[ok] = np.where(stepped, state[..., 0], np.nan)
        d_end[ok] = np.where(stepped, state[..., 1], np.nan)
        fall[ok] = f
    return {
        "step_time": step_time,
        "delta_error": step_time - np.asarray(delta, dtype=float),
        "theta1_end": th_end,
        "dtheta1_end": d_end,
        "end_error": np.hypot(
            th_end - np.asarray(theta1_h, dtype=float), d_end - np.asarray(dtheta1_h, dtype=float)
        ),
        "fall": fall,
    }
