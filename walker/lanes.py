"""The lane engine: step counting with ``SLOTS`` points in flight, advanced ``LANES`` at a time.

:func:`count_lanes` counts steps for a queue of points the way ``walker.stride._count_one`` does for
one. It holds ``SLOTS = GROUPS * LANES`` points; each tick advances every one of them by one Taylor
step:

1. per group of ``LANES`` slots, vector code (:mod:`walker.simd`): the Taylor polynomials of the step
   (``lane_taylor``), the step size per lane (scalar: a power), the state at the step's end
   (``lane_advance``);
2. for the slots whose step ends below ``theta1 = 0``, event location in the phases of
   :func:`walker.events.locate_heelstrike`: scalar per slot (on a contiguous copy of its polynomials),
   except the two Newton refinements (the start of the admissible part, the heelstrike), which run for
   all slots of the tick together, ``LANES`` at a time (``simd.lane_refine``) -- at one event per
   stride a group alone would rarely fill the lanes, hence several groups;
3. per slot: the jump, capture and the bookkeeping of points. A slot whose point falls, is captured
   or reaches ``n_max`` writes its result and takes the next point of the queue; a slot whose point
   strikes the ground applies the jump and starts the next stride of the same point. So the slots
   stay busy until the queue runs dry.

**Same results, bit for bit.** Every lane performs the single-point kernel's floating-point
operations in the same order, and the scalar parts call the very functions the single-point kernel
calls (``step_size``, the phases of ``locate_heelstrike``, ``section_state``, ``falls_backward``,
``jump``, ``captured``); this module is compiled without fast-math flags (the inlined functions take
the caller's flags, so that must stay so). :func:`count_lanes` thus returns exactly what the
single-point driver returns; the tests and ``benchmarks/accuracy.py --kernels`` compare them bit for
bit. One caveat: where numba uses Intel's SVML (``numba.config.USING_SVML``), LLVM may vectorize the
lane loops over ``sin``/``cos`` with SVML's functions, whose last bit can differ.

Each stride may have a slope of its own (``sigma > 0``: rough terrain, :mod:`walker.noise`): the
coefficients depend on the slope only through ``x = theta1 - gamma``, and the jump not at all, so a
slope per lane costs nothing in the vector code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .capture import captured
from .events import EV_HEEL, EV_HIP, _poly_dpoly, event_begin, event_outcome, event_prepare, event_scan
from .integrate import (
    _X,
    _Y,
    FALL_BACKWARD,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
    WS_COLS,
    falls_backward,
    step_size,
)
from .model import jump, section_state
from .philox import slope_draw
from .simd import (
    _LDTH,
    _LG,
    _LH,
    _LT,
    _LTH,
    _LV,
    _LVE,
    _LW,
    _LWE,
    _LX,
    _LXE,
    _LY,
    _LYE,
    _NROWS,
    LANES,
    POOL_ROWS,
    aligned_workspace,
    lane_advance,
    lane_refine,
    lane_taylor,
    lane_value,
)

__all__ = ["LANES", "GROUPS", "SLOTS", "count_lanes", "count_lanes_parallel", "parallel_blocks"]

# Points in flight: GROUPS groups of LANES lanes. The vector code runs a group at a time; the root
# refinements of a tick run for all slots together, so more slots fill lane_refine's lanes better
# (2 groups leave them half empty; beyond 4 the gain is lost in the larger working set).
GROUPS = 4
SLOTS = GROUPS * LANES

# Rows of the per-slot event state (shape (_NES, SLOTS)): theta1 at the step's start and end, the
# refined root (first the start of the admissible part, then the heelstrike), the hip's time, and a
# bracket with the values at its ends.
_ETS, _ETE, _ER, _EB, _ELO, _EHI, _EFLO, _EFHI = range(8)
_NES = 8


@njit(cache=True, nogil=True)
def _begin(ls, l, th, dth, g):
    """Start a stride of lane ``l`` from ``(th, dth)`` on T(H) at slope ``g``: FALL_NONE and the
    lane's state set, or the cause decided at t = 0 (as walker.integrate.integrate_step)."""
    if not (math.isfinite(th) and math.isfinite(dth)) or th <= 0.0:
        return FALL_INVALID
    if falls_backward(th, dth, g):
        return FALL_BACKWARD
    th1, v, y, w = section_state(th, dth)
    ls[_LX, l] = th1 - g
    ls[_LV, l] = v
    ls[_LY, l] = y
    ls[_LW, l] = w
    ls[_LT, l] = 0.0
    ls[_LG, l] = g
    ls[_LTH, l] = th
    ls[_LDTH, l] = dth
    return FALL_NONE


@njit(cache=True, nogil=True, inline="always")
def _slope(gamma, sigma, key, idx, i, k):
    # idx is not read without noise: the deterministic drivers pass an empty one
    return gamma if sigma == 0.0 else slope_draw(gamma, sigma, key, idx[i], k)


@njit(cache=True, nogil=True)
def _idle(ls, l):
    # A lane without a point integrates a harmless state (no denormals, no NaN) until the end.
    ls[_LX, l] = 0.2
    ls[_LV, l] = -0.2
    ls[_LY, l] = 0.4
    ls[_LW, l] = 0.01


@njit(cache=True, nogil=True)
def _take(ls, l, th_in, dth_in, idx, nxt, stride, gamma, sigma, key, o_s, o_th, o_dth, o_f):
    """Give lane ``l`` of group ``ls`` the next point of the queue that needs integrating (points
    decided at t = 0 are written out on the way). Returns ``(point, nxt)``; point -1: queue empty."""
    n = th_in.size
    while nxt < n:
        i = nxt
        nxt += stride
        th, dth = th_in[i], dth_in[i]
        c = _begin(ls, l, th, dth, _slope(gamma, sigma, key, idx, i, 0))
        if c == FALL_NONE:
            return i, nxt
        o_s[i] = 0
        o_th[i] = th
        o_dth[i] = dth
        o_f[i] = c
    _idle(ls, l)
    return -1, nxt


@njit(cache=True, nogil=True)
def _pool_refine(members, count, polys, n, es, known_fhi, PP, buf, out):
    """The roots of the polynomials ``polys[s]`` of the slots ``members[:count]`` (bracket and the
    values at its ends in ``es``), LANES at a time (:func:`walker.simd.lane_refine`): to ``es[_ER]``."""
    for c0 in range(0, count, LANES):
        m = min(LANES, count - c0)
        for j in range(m):
            s = members[c0 + j]
            for k in range(n + 1):
                PP[k, j] = polys[s, k]
            buf[0, j] = es[_ELO, s]
            buf[1, j] = es[_EHI, s]
            buf[2, j] = es[_EFLO, s]
            buf[3, j] = es[_EFHI, s]
        if not known_fhi:
            lane_value(PP, n, buf[1], buf[3])
        lane_refine(PP, n, buf[0], buf[1], buf[2], buf[3], m, out)
        for j in range(m):
            es[_ER, members[c0 + j]] = out[j]


@njit(cache=True, nogil=True)
def count_lanes(
    th_in,
    dth_in,
    idx,
    first,
    stride,
    gamma,
    sigma,
    key,
    n_max,
    order,
    tol,
    h_max,
    t_max,
    dt_scan,
    cap,
    o_s,
    o_th,
    o_dth,
    o_f,
):
    """Count steps for the points ``first, first + stride, ...`` of ``th_in``, ``dth_in`` (flat
    arrays of ``(theta1, theta1')`` on T(H)), writing ``o_s`` (steps), ``o_th``, ``o_dth`` (end
    state) and ``o_f`` (cause) at the same indices: the results of
    ``walker.stride._count_one`` (``sigma == 0``) or ``walker.noise._noisy_one`` (stride ``k`` of point
    ``i`` at ``walker.philox.slope_draw(gamma, sigma, key, idx[i], k)``), bit for bit. ``cap``: a
    ``walker.capture.CaptureIndex`` (``NO_CAPTURE`` under noise)."""
    nord = order + 1
    lw = aligned_workspace(GROUPS)
    ls = np.zeros((GROUPS, _NROWS, LANES))
    ex = np.zeros((SLOTS, WS_COLS))  # each slot's polynomials, contiguous, for event location
    ey = np.zeros((SLOTS, WS_COLS))
    eg = np.zeros((SLOTS, WS_COLS))
    es = np.zeros((_NES, SLOTS))
    PP = np.zeros((POOL_ROWS, LANES))
    buf = np.zeros((4, LANES))
    out = np.zeros(LANES)
    pool = np.zeros(SLOTS, dtype=np.int64)
    pt = np.full(SLOTS, -1, dtype=np.int64)
    steps = np.zeros(SLOTS, dtype=np.int64)
    touched = np.zeros(SLOTS, dtype=np.bool_)
    last = np.zeros(SLOTS, dtype=np.bool_)
    event = np.zeros(SLOTS, dtype=np.bool_)
    hip = np.zeros(SLOTS, dtype=np.bool_)
    busy = np.zeros(GROUPS, dtype=np.int64)  # slots with a point, per group
    nxt = np.int64(first)  # prange hands blocks as unsigned integers: unsigned + signed is a float in numba
    step = np.int64(stride)
    for s in range(SLOTS):
        g, l = s // LANES, s % LANES
        pt[s], nxt = _take(ls[g], l, th_in, dth_in, idx, nxt, step, gamma, sigma, key, o_s, o_th, o_dth, o_f)
        if pt[s] >= 0:
            busy[g] += 1
    active = busy.sum()
    while active > 0:
        for g in range(GROUPS):
            if busy[g] == 0:
                continue
            lsg = ls[g]
            lwg = lw[g]
            lane_taylor(lwg, lsg, order)
            for l in range(LANES):
                h = step_size(
                    lwg[_X, order, l],
                    lwg[_Y, order, l],
                    lwg[_X, nord, l],
                    lwg[_Y, nord, l],
                    order,
                    tol,
                    h_max,
                )
                t = lsg[_LT, l]
                last[g * LANES + l] = False
                if t + h >= t_max:
                    h = t_max - t
                    last[g * LANES + l] = True
                lsg[_LH, l] = h
            lane_advance(lwg, lsg, nord)
        # Events, in the phases of walker.events.locate_heelstrike; the two root refinements run for
        # all slots of the tick together (lane_refine).
        npool = 0
        for s in range(SLOTS):
            event[s] = False
            if pt[s] < 0:
                continue
            g, l = s // LANES, s % LANES
            gam = ls[g, _LG, l]
            th_end = ls[g, _LXE, l] + gam
            if th_end < 0.0:
                event[s] = True
                for k in range(nord + 1):
                    ex[s, k] = lw[g, _X, k, l]
                    ey[s, k] = lw[g, _Y, k, l]
                th_start = event_begin(ex[s], ls[g, _LX, l], gam)
                es[_ETS, s] = th_start
                es[_ETE, s] = th_end
                es[_ER, s] = 0.0  # a, where no refinement is needed
                if th_start >= 0.0:
                    es[_ELO, s] = 0.0
                    es[_EHI, s] = ls[g, _LH, l]
                    es[_EFLO, s] = th_start
                    pool[npool] = s
                    npool += 1
        _pool_refine(pool, npool, ex, nord, es, False, PP, buf, out)
        npool = 0
        for s in range(SLOTS):
            if not event[s]:
                continue
            g, l = s // LANES, s % LANES
            gam = ls[g, _LG, l]
            a = es[_ER, s]
            hp, b, slope, g_err = event_prepare(
                ex[s], ey[s], eg[s], nord, ls[g, _LH, l], a, es[_ETS, s], es[_ETE, s], gam
            )
            found, lo, hi, flo, fhi, tch = event_scan(eg[s], nord, a, b, dt_scan, slope, g_err, touched[s])
            touched[s] = tch
            hip[s] = hp
            es[_EB, s] = b
            es[_ER, s] = -1.0
            if found:
                es[_ELO, s] = lo
                es[_EHI, s] = hi
                es[_EFLO, s] = flo
                es[_EFHI, s] = fhi
                pool[npool] = s
                npool += 1
        _pool_refine(pool, npool, eg, nord, es, True, PP, buf, out)
        for s in range(SLOTS):
            i = pt[s]
            if i < 0:
                continue
            g, l = s // LANES, s % LANES
            lsg = ls[g]
            gam = lsg[_LG, l]
            cause = -1  # -1: the stride goes on; else its outcome (FALL_NONE: a heelstrike)
            tau = 0.0
            if event[s]:
                ev, tau = event_outcome(es[_ER, s], hip[s], es[_EB, s])
                if ev == EV_HEEL:
                    cause = FALL_NONE
                elif ev == EV_HIP:
                    cause = FALL_CONTACT_AWAY if touched[s] else FALL_HIP_GROUND
            if cause < 0:
                x_end = lsg[_LXE, l]
                v_end = lsg[_LVE, l]
                lsg[_LX, l] = x_end
                lsg[_LV, l] = v_end
                lsg[_LY, l] = lsg[_LYE, l]
                lsg[_LW, l] = lsg[_LWE, l]
                lsg[_LT, l] += lsg[_LH, l]
                if last[s]:
                    cause = FALL_TIMEOUT
                elif x_end > 0.0 and v_end > 0.0:
                    cause = FALL_BACKWARD
                else:
                    continue
            th = lsg[_LTH, l]
            dth = lsg[_LDTH, l]
            done = True
            if cause == FALL_NONE:
                th1m, d1m = _poly_dpoly(ex[s], nord, tau)
                th, dth, _, _ = jump(th1m + gam, d1m)
                steps[s] += 1
                kc = captured(th, dth, steps[s], n_max, cap)
                if kc >= 0:
                    steps[s] = n_max
                    th = cap.points[kc, 0]
                    dth = cap.points[kc, 1]
                elif steps[s] < n_max:
                    cause = _begin(lsg, l, th, dth, _slope(gamma, sigma, key, idx, i, steps[s]))
                    touched[s] = False
                    done = cause != FALL_NONE
            if not done:
                continue
            o_s[i] = steps[s]
            o_th[i] = th
            o_dth[i] = dth
            o_f[i] = cause
            pt[s], nxt = _take(
                lsg, l, th_in, dth_in, idx, nxt, step, gamma, sigma, key, o_s, o_th, o_dth, o_f
            )
            steps[s] = 0
            touched[s] = False
            if pt[s] < 0:
                busy[g] -= 1
                active -= 1


@njit(cache=True, nogil=True, parallel=True)
def count_lanes_parallel(
    th,
    dth,
    idx,
    gamma,
    sigma,
    key,
    n_max,
    order,
    tol,
    h_max,
    t_max,
    dt_scan,
    cap,
    o_s,
    o_th,
    o_dth,
    o_f,
    nblocks,
):
    """:func:`count_lanes` over ``nblocks`` interleaved blocks of the points (numba ``prange``): the
    points of the basin cost ``n_max`` strides each and cluster in space, so every block gets a fair
    share of them; each block runs one lane engine."""
    for blk in prange(nblocks):
        count_lanes(
            th,
            dth,
            idx,
            blk,
            nblocks,
            gamma,
            sigma,
            key,
            n_max,
            order,
            tol,
            h_max,
            t_max,
            dt_scan,
            cap,
            o_s,
            o_th,
            o_dth,
            o_f,
        )


def parallel_blocks(n_points, n_threads):
    """How many blocks :func:`count_lanes_parallel` splits ``n_points`` into on ``n_threads``: a
    multiple of the threads (numba hands each thread an equal share of the blocks), at most 16 a
    thread, and blocks of at least 128 points a slot where there are few points -- a block ends when
    its last slot does, so blocks of few points leave slots idle at the end."""
    per_thread = min(16, n_points // (SLOTS * 128 * n_threads))
    return max(1, n_threads * max(1, per_thread))
