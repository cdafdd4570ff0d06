"""The lane engine: step counting with ``LANES`` points advanced in lockstep.

:func:`count_lanes` counts steps for a queue of points the way ``walker.stride._count_one`` does for
one, but with ``LANES`` points in flight: one call of :func:`walker.simd.lane_taylor` gives every
lane its step's Taylor polynomials (vector code), :func:`walker.simd.lane_advance` evaluates them at
each lane's step size (vector code), and what does not vectorize well stays scalar per lane: the
step size (a power), event location (:func:`walker.events.locate_heelstrike`, on a copy of the lane's
polynomials), the jump, capture and the bookkeeping of points. A lane whose point falls, is captured
or reaches ``n_max`` writes its result and takes the next point of the queue; a lane whose point
strikes the ground applies the jump and starts the next stride of the same point. So the lanes stay
busy until the queue runs dry.

**Same results, bit for bit.** Every lane performs the single-point kernel's floating-point
operations in the same order, and the scalar parts call the very functions the single-point kernel
calls (``step_size``, ``locate_heelstrike``, ``section_state``, ``falls_backward``, ``jump``,
``captured``); this module is compiled without fast-math flags (``step_size`` and
``locate_heelstrike`` are inlined, so they must stay so). :func:`count_lanes` thus returns exactly
what the single-point driver returns; the tests and ``benchmarks/accuracy.py --kernels`` compare them
bit for bit. One caveat: where numba uses Intel's SVML (``numba.config.USING_SVML``), LLVM may
vectorize the lane loops over ``sin``/``cos`` with SVML's functions, whose last bit can differ.

Each stride may have a slope of its own (``sigma > 0``: rough terrain, :mod:`walker.noise`): the
coefficients depend on the slope only through ``x = theta1 - gamma``, and the jump not at all, so a
slope per lane costs nothing in the vector code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .capture import captured
from .events import EV_HEEL, EV_HIP, _dpoly, _poly, locate_heelstrike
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
    aligned_workspace,
    lane_advance,
    lane_taylor,
)

__all__ = ["LANES", "count_lanes", "count_lanes_parallel", "parallel_blocks"]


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
    n = th_in.size
    nord = order + 1
    lw = aligned_workspace()
    ls = np.zeros((_NROWS, LANES))
    px = np.zeros(WS_COLS)  # the lane's polynomials, contiguous, for event location
    py = np.zeros(WS_COLS)
    pg = np.zeros(WS_COLS)
    pt = np.full(LANES, -1, dtype=np.int64)
    steps = np.zeros(LANES, dtype=np.int64)
    touched = np.zeros(LANES, dtype=np.bool_)
    last = np.zeros(LANES, dtype=np.bool_)
    nxt = np.int64(first)  # prange hands blocks as unsigned integers: unsigned + signed is a float in numba
    active = 0
    for l in range(LANES):
        _idle(ls, l)
    for l in range(LANES):
        # take points until one needs integrating
        while nxt < n:
            i = nxt
            nxt += np.int64(stride)
            th, dth = th_in[i], dth_in[i]
            c = _begin(ls, l, th, dth, _slope(gamma, sigma, key, idx, i, 0))
            if c == FALL_NONE:
                pt[l] = i
                steps[l] = 0
                touched[l] = False
                active += 1
                break
            o_s[i] = 0
            o_th[i] = th
            o_dth[i] = dth
            o_f[i] = c
    while active > 0:
        lane_taylor(lw, ls, order)
        for l in range(LANES):
            h = step_size(
                lw[_X, order, l], lw[_Y, order, l], lw[_X, nord, l], lw[_Y, nord, l], order, tol, h_max
            )
            t = ls[_LT, l]
            last[l] = False
            if t + h >= t_max:
                h = t_max - t
                last[l] = True
            ls[_LH, l] = h
        lane_advance(lw, ls, nord)
        for l in range(LANES):
            i = pt[l]
            if i < 0:
                continue
            g = ls[_LG, l]
            x_end = ls[_LXE, l]
            v_end = ls[_LVE, l]
            th_end = x_end + g
            h = ls[_LH, l]
            cause = -1  # -1: the stride goes on; else its outcome (FALL_NONE: a heelstrike)
            if th_end < 0.0:
                for k in range(nord + 1):
                    px[k] = lw[_X, k, l]
                    py[k] = lw[_Y, k, l]
                ev, tau, tch = locate_heelstrike(
                    px, py, pg, nord, h, ls[_LX, l], g, th_end, dt_scan, touched[l]
                )
                touched[l] = tch
                if ev == EV_HEEL:
                    cause = FALL_NONE
                elif ev == EV_HIP:
                    cause = FALL_CONTACT_AWAY if tch else FALL_HIP_GROUND
            if cause < 0:
                ls[_LX, l] = x_end
                ls[_LV, l] = v_end
                ls[_LY, l] = ls[_LYE, l]
                ls[_LW, l] = ls[_LWE, l]
                ls[_LT, l] += h
                if last[l]:
                    cause = FALL_TIMEOUT
                elif x_end > 0.0 and v_end > 0.0:
                    cause = FALL_BACKWARD
                else:
                    continue
            th = ls[_LTH, l]
            dth = ls[_LDTH, l]
            done = False
            if cause == FALL_NONE:
                th, dth, _, _ = jump(_poly(px, nord, tau) + g, _dpoly(px, nord, tau))
                steps[l] += 1
                kc = captured(th, dth, steps[l], n_max, cap)
                if kc >= 0:
                    steps[l] = n_max
                    th = cap.points[kc, 0]
                    dth = cap.points[kc, 1]
                    done = True
                elif steps[l] >= n_max:
                    done = True
                else:
                    cause = _begin(ls, l, th, dth, _slope(gamma, sigma, key, idx, i, steps[l]))
                    touched[l] = False
                    done = cause != FALL_NONE
            else:
                done = True
            if not done:
                continue
            o_s[i] = steps[l]
            o_th[i] = th
            o_dth[i] = dth
            o_f[i] = cause
            # refill the lane from the queue
            pt[l] = -1
            active -= 1
            _idle(ls, l)
            while nxt < n:
                j = nxt
                nxt += np.int64(stride)
                th, dth = th_in[j], dth_in[j]
                c = _begin(ls, l, th, dth, _slope(gamma, sigma, key, idx, j, 0))
                if c == FALL_NONE:
                    pt[l] = j
                    steps[l] = 0
                    touched[l] = False
                    active += 1
                    break
                o_s[j] = 0
                o_th[j] = th
                o_dth[j] = dth
                o_f[j] = c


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
    thread, and blocks of at least 256 points a lane where there are few points -- a block ends when
    its last lane does, so blocks of few points leave lanes idle at the end."""
    per_thread = min(16, n_points // (LANES * 256 * n_threads))
    return max(1, n_threads * max(1, per_thread))
