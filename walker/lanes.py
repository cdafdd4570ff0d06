"""The lane engine: step counting with ``SLOTS`` points in flight, advanced ``LANES`` at a time.

:func:`count_lanes` counts steps for a queue of points the way ``walker.stride._count_one`` does for
one. It holds ``SLOTS = GROUPS * LANES`` points; each tick advances every one of them by one Taylor
step:

1. per group of ``LANES`` slots, vector code (:mod:`walker.simd`): the Taylor polynomials of the step
   (``lane_taylor``), the step size per lane (scalar: a power), the state at the step's end
   (``lane_advance``) and, where a step of the group ends below ``theta1 = 0``, the phases of
   :func:`walker.events.locate_heelstrike` that need no root (``lane_heel_prepare``: the polynomial of
   ``g``, the bounds of the scan and whether the scan from 0 ends at once, as it does on most such
   steps);
2. for the slots whose step ends below ``theta1 = 0``, the rest of event location, for all slots of
   the tick together: the two Newton refinements (the start of the admissible part, the heelstrike),
   ``LANES`` at a time (``simd.lane_refine``), and between them the scans of ``g`` (:func:`_pool_scan`:
   each round evaluates every scanning slot's next node, ``LANES`` slots at a time, then takes each
   slot's decision in scalar code) -- at about one scan and two refinements a stride, a group alone
   would rarely fill the lanes, hence several groups. A step on which the hip reaches the ground (a
   fall) takes the scalar phases, as the single-point kernel;
3. per slot: the jump, capture and the bookkeeping of points. A slot whose point falls, is captured
   or reaches ``n_max`` writes its result and takes the next point of the queue; a slot whose point
   strikes the ground applies the jump and starts the next stride of the same point. So the slots
   stay busy until the queue runs dry.

**Same results, bit for bit.** Every lane performs the single-point kernel's floating-point
operations in the same order (``simd.lane_step_size`` those of ``step_size``), and the scalar parts
call the very functions the single-point kernel calls (the phases of ``locate_heelstrike``,
``section_state``, ``falls_backward``, ``jump``, ``captured``) or take the same decisions on the same
values (the pooled scan); this module is compiled without fast-math flags (the inlined functions
take the caller's flags, so that must stay so). :func:`count_lanes` thus returns exactly what the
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
from numba.np.numpy_support import carray

from ._jit import njit, prange
from .capture import captured
from .events import (
    EV_HEEL,
    EV_HIP,
    _extremum,
    _poly,
    _poly_dpoly,
    event_begin,
    event_outcome,
    event_prepare,
    event_scan,
)
from .integrate import (
    _G,
    _X,
    _Y,
    FALL_BACKWARD,
    FALL_CONTACT_AWAY,
    FALL_HIP_GROUND,
    FALL_INVALID,
    FALL_NONE,
    FALL_TIMEOUT,
    WS_COLS,
)
from .models.equations import falls_backward, impact, section_state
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
    _NEV,
    _NROWS,
    _VFAST,
    _VGE,
    _VSL,
    _VTS,
    _VX0,
    LANES,
    POOL_ROWS,
    _lane_poly2,
    _stack,
    _view,
    aligned_workspace,
    lane_advance,
    lane_heel_prepare,
    lane_refine,
    lane_step_size,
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

_HALF_PI = 0.5 * math.pi  # as walker.events.event_prepare

# Rows of the scan's state per slot (shape (_NSC, SLOTS)): event_scan's ta and g, g' there, b, the
# bounds slope and g_err, the next node and g, g' at it.
_STA, _SGA, _SDGA, _SB, _SSL, _SGE, _SNODE, _SGV, _SDGV = range(9)
_NSC = 9
# Where a slot's scan stands: done; at ta, to choose the next node; the next node is a (g there is
# not known), ta + skip (a stretch without a zero skipped), or the end of a sub-interval of at most
# dt_scan.
_K_DONE, _K_DECIDE, _K_START, _K_FAR, _K_NEAR = range(5)

# Sizes of the refinements' stack arrays (a polynomial a lane, the brackets, the roots).
_PP_SIZE = POOL_ROWS * LANES
_BUF_SIZE = 4 * LANES
_OUT_SIZE = LANES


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


@njit(cache=True, nogil=True, inline="always")
def _pool_refine(members, count, lw, row, n, es, known_fhi, PP, buf, out):
    """The roots of the slots ``members[:count]``' polynomials ``lw[g, row, :, l]`` (for ``row ==
    _X`` with ``X[0]`` shifted to ``theta1``, ``es[_ETS]``, as ``event_begin`` leaves it; bracket
    and the values at its ends in ``es``), LANES at a time (:func:`walker.simd.lane_refine`): to
    ``es[_ER]``."""
    for c0 in range(0, count, LANES):
        m = min(LANES, count - c0)
        for j in range(m):
            s = members[c0 + j]
            g, l = s // LANES, s % LANES
            for k in range(n + 1):
                PP[k, j] = lw[g, row, k, l]
            if row == _X:
                PP[0, j] = es[_ETS, s]
            buf[0, j] = es[_ELO, s]
            buf[1, j] = es[_EHI, s]
            buf[2, j] = es[_EFLO, s]
            buf[3, j] = es[_EFHI, s]
        if not known_fhi:
            lane_value(PP, n, _view(buf, 1), _view(buf, 3))
        lane_refine(PP, n, _view(buf, 0), _view(buf, 1), _view(buf, 2), _view(buf, 3), m, out)
        for j in range(m):
            es[_ER, members[c0 + j]] = out[j]


@njit(cache=True, nogil=True, inline="always")
def _found(es, s, lo, hi, flo, fhi):
    es[_ELO, s] = lo
    es[_EHI, s] = hi
    es[_EFLO, s] = flo
    es[_EFHI, s] = fhi


@njit(cache=True, nogil=True, inline="always")
def _pool_scan(members, m, lw, es, sc, kind, touched, PPs, buf, eg, n, dt_scan, found, nfound):
    """:func:`walker.events.event_scan` for the slots ``members[:m]`` together (their polynomials
    ``g`` in ``lw[g, _G]``; ``a``, ``b`` and the bounds in ``sc``): every round evaluates each slot's
    next node, ``LANES`` slots at a time (``simd._lane_poly2``), then takes each slot's decision as
    ``event_scan`` does -- the same nodes, values and decisions per slot, so the same results; the
    latency of one slot's chain of evaluations is shared by all. A slot whose zero is bracketed gets
    its bracket in ``es`` and is appended to ``found``; ``touched`` is updated. Returns the new
    length of ``found``."""
    top = ((n + 8) // 8) * 8 - 1
    for j in range(m):
        s = members[j]
        g, l = s // LANES, s % LANES
        c, jl = j // LANES, j % LANES
        for k in range(n + 1):
            PPs[c, k, jl] = lw[g, _G, k, l]
        ta = sc[_STA, s]
        g0, g1 = PPs[c, 0, jl], PPs[c, 1, jl]
        if (
            ta == 0.0
            and g0 != 0.0
            and g1 != 0.0
            and math.isfinite(sc[_SSL, s])
            and math.isfinite(sc[_SGE, s])
        ):
            sc[_SGA, s] = g0  # event_scan's shortcut at 0: Horner's values there
            sc[_SDGA, s] = g1
            kind[s] = _K_DECIDE
        else:
            sc[_SNODE, s] = ta
            kind[s] = _K_START
    nch = (m + LANES - 1) // LANES
    while True:
        pending = 0
        for j in range(m):
            s = members[j]
            if kind[s] == _K_DECIDE:
                ta = sc[_STA, s]
                b = sc[_SB, s]
                slope = sc[_SSL, s]
                if not (ta < b):
                    kind[s] = _K_DONE
                    continue
                skip = (abs(sc[_SGA, s]) - sc[_SGE, s]) / slope if slope > 0.0 else b - ta
                if skip > dt_scan:
                    if ta + skip >= b:
                        kind[s] = _K_DONE
                        continue
                    sc[_SNODE, s] = ta + skip
                    kind[s] = _K_FAR
                else:
                    sc[_SNODE, s] = min(ta + dt_scan, b)
                    kind[s] = _K_NEAR
            if kind[s] != _K_DONE:
                pending += 1
        if pending == 0:
            return nfound
        for c in range(nch):
            for jl in range(LANES):
                j = c * LANES + jl
                buf[0, jl] = sc[_SNODE, members[j]] if j < m and kind[members[j]] != _K_DONE else 0.0
            _lane_poly2(_view(PPs, c), top, buf)
            for jl in range(min(LANES, m - c * LANES)):
                s = members[c * LANES + jl]
                sc[_SGV, s] = buf[1, jl]
                sc[_SDGV, s] = buf[2, jl]
        for j in range(m):
            s = members[j]
            kd = kind[s]
            if kd == _K_DONE:
                continue
            if kd != _K_NEAR:  # a node of the start or of a skip: the scan goes on from there
                if kd == _K_FAR:
                    sc[_STA, s] = sc[_SNODE, s]
                sc[_SGA, s] = sc[_SGV, s]
                sc[_SDGA, s] = sc[_SDGV, s]
                kind[s] = _K_DECIDE
                continue
            ta, tb = sc[_STA, s], sc[_SNODE, s]
            ga, dga = sc[_SGA, s], sc[_SDGA, s]
            gb, dgb = sc[_SGV, s], sc[_SDGV, s]
            hit = False
            if ga > 0.0 and gb <= 0.0:
                _found(es, s, ta, tb, ga, gb)
                hit = True
            elif ga <= 0.0 and gb > 0.0:
                touched[s] = True
            elif dga * dgb < 0.0:  # a graze, rare: the extremum in scalar code, on a copy of g
                c, jl = j // LANES, j % LANES
                for k in range(n + 1):
                    eg[s, k] = PPs[c, k, jl]
                te = _extremum(_view(eg, s), n, ta, tb, dga)
                ge = _poly(_view(eg, s), n, te)
                if ga > 0.0 and ge <= 0.0:
                    _found(es, s, ta, te, ga, ge)
                    hit = True
                elif ga <= 0.0 and ge > 0.0:
                    touched[s] = True
                    _found(es, s, te, tb, ge, gb)
                    hit = True
            if hit:
                kind[s] = _K_DONE
                found[nfound] = s
                nfound += 1
            else:
                sc[_STA, s] = tb
                sc[_SGA, s] = gb
                sc[_SDGA, s] = dgb
                kind[s] = _K_DECIDE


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
    mp,
    cfg,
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
    ``walker.capture.CaptureIndex`` (``NO_CAPTURE`` under noise). ``mp``: the model's kernel
    parameters (``walker.models.Model.kernel_params``); ``cfg``: the integrator settings
    ``(order, tol, h_max, t_max, dt_scan)``."""
    order, tol, h_max, t_max, dt_scan = cfg
    nord = order + 1
    lw = aligned_workspace(GROUPS)
    ls = np.zeros((GROUPS, _NROWS, LANES))
    ex = np.zeros((SLOTS, WS_COLS))  # each slot's polynomials, contiguous, for event location
    ey = np.zeros((SLOTS, WS_COLS))
    eg = np.zeros((SLOTS, WS_COLS))
    es = np.zeros((_NES, SLOTS))
    hv = np.zeros((GROUPS, _NEV, LANES))  # lane_heel_prepare's results
    sc = np.zeros((_NSC, SLOTS))
    kind = np.zeros(SLOTS, dtype=np.int64)
    PPs = np.zeros((GROUPS, POOL_ROWS, LANES))  # the scan's polynomials, LANES slots a block
    scan = np.zeros(SLOTS, dtype=np.int64)
    # The refinements' pools on the stack: arrays without a meminfo, which numba's calls do not
    # count references of (atomic operations, twice per array argument and call).
    PP = carray(_stack(_PP_SIZE), (POOL_ROWS, LANES))
    PP[:] = 0.0
    buf = carray(_stack(_BUF_SIZE), (4, LANES))
    out = carray(_stack(_OUT_SIZE), (LANES,))
    no_cap = cap.dims[3] == 0  # walker.capture.captured's first test, once
    pool = np.zeros(SLOTS, dtype=np.int64)
    pt = np.full(SLOTS, -1, dtype=np.int64)
    steps = np.zeros(SLOTS, dtype=np.int64)
    touched = np.zeros(SLOTS, dtype=np.bool_)
    last = np.zeros((GROUPS, LANES), dtype=np.bool_)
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
            lsg = _view(ls, g)
            lwg = _view(lw, g)
            lane_taylor(lwg, lsg, order, mp)
            lane_step_size(lwg, lsg, order, tol, h_max, t_max, _view(last, g))
            lane_advance(lwg, lsg, nord)
            ends = False  # any step of a point in the group ending below theta1 = 0
            for l in range(LANES):
                ends |= pt[g * LANES + l] >= 0 and lsg[_LXE, l] + lsg[_LG, l] < 0.0
            if ends:
                lane_heel_prepare(lwg, lsg, nord, dt_scan, _view(hv, g))
        # Events, in the phases of walker.events.locate_heelstrike: what needs no root for a group at
        # a time (lane_heel_prepare, above), the root refinements and the scans for all slots of the
        # tick together (lane_refine, _pool_scan); the hip reaching the ground (a fall, rare) in the
        # scalar phases, as the single-point kernel.
        npool = 0
        for s in range(SLOTS):
            event[s] = False
            if pt[s] < 0:
                continue
            g, l = s // LANES, s % LANES
            th_end = ls[g, _LXE, l] + ls[g, _LG, l]
            if th_end < 0.0:
                event[s] = True
                th_start = hv[g, _VTS, l]
                hip[s] = th_end <= -_HALF_PI
                es[_ETS, s] = th_start
                es[_ETE, s] = th_end
                es[_ER, s] = 0.0  # a, where no refinement is needed
                if th_start >= 0.0:
                    es[_ELO, s] = 0.0
                    es[_EHI, s] = ls[g, _LH, l]
                    es[_EFLO, s] = th_start
                    pool[npool] = s
                    npool += 1
        _pool_refine(pool, npool, lw, _X, nord, es, False, PP, buf, out)
        npool = 0
        nscan = 0
        for s in range(SLOTS):
            if not event[s]:
                continue
            g, l = s // LANES, s % LANES
            a = es[_ER, s]
            es[_ER, s] = -1.0
            if hip[s]:
                gam = ls[g, _LG, l]
                for k in range(nord + 1):
                    ex[s, k] = lw[g, _X, k, l]
                    ey[s, k] = lw[g, _Y, k, l]
                event_begin(_view(ex, s), ls[g, _LX, l], gam)
                _, b, slope, g_err = event_prepare(
                    _view(ex, s),
                    _view(ey, s),
                    _view(eg, s),
                    nord,
                    ls[g, _LH, l],
                    a,
                    es[_ETS, s],
                    es[_ETE, s],
                    gam,
                )
                found, lo, hi, flo, fhi, tch = event_scan(
                    _view(eg, s), nord, a, b, dt_scan, slope, g_err, touched[s]
                )
                touched[s] = tch
                es[_EB, s] = b
                if found:
                    _found(es, s, lo, hi, flo, fhi)
                    for k in range(nord + 1):
                        lw[g, _G, k, l] = eg[s, k]  # where the refinement reads g
                    pool[npool] = s
                    npool += 1
                continue
            es[_EB, s] = ls[g, _LH, l]
            if a == 0.0 and hv[g, _VFAST, l] != 0.0:
                continue  # the scan from 0 ends at once: no zero on the step
            sc[_STA, s] = a
            sc[_SB, s] = es[_EB, s]
            sc[_SSL, s] = hv[g, _VSL, l]
            sc[_SGE, s] = hv[g, _VGE, l]
            scan[nscan] = s
            nscan += 1
        npool = _pool_scan(scan, nscan, lw, es, sc, kind, touched, PPs, buf, eg, nord, dt_scan, pool, npool)
        _pool_refine(pool, npool, lw, _G, nord, es, True, PP, buf, out)
        for s in range(SLOTS):
            i = pt[s]
            if i < 0:
                continue
            g, l = s // LANES, s % LANES
            lsg = _view(ls, g)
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
                if last[g, l]:
                    cause = FALL_TIMEOUT
                elif x_end > 0.0 and v_end > 0.0:
                    cause = FALL_BACKWARD
                else:
                    continue
            th = lsg[_LTH, l]
            dth = lsg[_LDTH, l]
            done = True
            if cause == FALL_NONE:
                if not hip[s]:  # X as event_prepare leaves it (the hip's path made ex[s] itself)
                    for k in range(nord + 1):
                        ex[s, k] = lw[g, _X, k, l]
                    ex[s, 0] = hv[g, _VX0, l]
                th1m, d1m = _poly_dpoly(_view(ex, s), nord, tau)
                th, dth, _, _ = impact(th1m + gam, d1m, gam, mp)
                steps[s] += 1
                kc = -1 if no_cap else captured(th, dth, steps[s], n_max, cap)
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
    mp,
    cfg,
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
            mp,
            cfg,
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
