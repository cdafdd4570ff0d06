"""Vector building blocks of the lane engine: Taylor coefficients and Horner steps for ``LANES`` points.

The single-point kernel (:mod:`walker.integrate`) spends most of a stride in the recurrences of the
Taylor coefficients, short loops over the order run for one point at a time, and in Horner
evaluations, chains of dependent multiply-adds. Here the same computations run for ``LANES`` points
at once, with the lane as the innermost, unit-stride index of every array: each loop over lanes is a
fixed-width vector loop LLVM turns into SIMD instructions, and the ``LANES`` independent chains hide
each other's latency.

Every lane performs the single-point kernel's floating-point operations in the same order (the two
interleaved partial sums of the recurrences, fused multiply-adds of ``fastmath={"contract"}`` in the
recurrences only, unfused Horner schemes), so the results are the same bit for bit. Accumulators
live in stack arrays (:func:`_stack`): memory LLVM knows to alias nothing else, which is what lets it
keep them in registers and vectorize the lane loops over arrays it cannot prove apart.

Two things about arrays that the inner loops pay for: the rows of a lane workspace are taken as arrays
of a shape known at compile time (:func:`_plane`), so that LLVM addresses them with constant offsets
(with the workspace's run-time strides the recurrences' loop spends as many instructions on addresses
and spilled pointers as on arithmetic); and views are made without a reference to their memory
(:func:`_view`), since numba counts the references of every view, and of every array argument of a
call, with atomic operations.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import populate_array
from numba.np.numpy_support import carray

from ._jit import njit
from .events import NEWTON_MAX, secant_start
from .integrate import _C, _CY, _FM, _G, _H_MIN, _S, _SY, _V, _W, _X, _Y, WS_COLS, WS_ROWS
from .models.equations import swing_coefficient, swing_start

__all__ = [
    "LANES",
    "POOL_ROWS",
    "lane_taylor",
    "lane_step_size",
    "lane_advance",
    "lane_heel_prepare",
    "lane_refine",
    "lane_value",
    "aligned_workspace",
]

# 8 doubles: two AVX2 registers (one AVX-512) per lane vector. 4 leaves the latency of the
# accumulating multiply-adds exposed, 16 runs out of vector registers (10 accumulators per lane).
LANES = 8

# Rows of the lane state (shape (_NROWS, LANES)).
_LX, _LV, _LY, _LW, _LT, _LG, _LTH, _LDTH, _LH, _LXE, _LVE, _LYE, _LWE = range(13)
_NROWS = 13

# Rows of lane_heel_prepare's results (shape (_NEV, LANES)).
_VTS, _VX0, _VSL, _VGE, _VFAST = range(5)
_NEV = 5

_TAYLOR_STACK = 20 * LANES
_HORNER_STACK = 4 * LANES
_REFINE_STACK = 8 * LANES
_POLY2_STACK = 2 * LANES
_STEP_STACK = 5 * LANES
_PREP_STACK = 12 * LANES
# Rows of a pool of polynomials for lane_refine: the largest degree (MAX_ORDER + 1) rounded up to
# whole blocks of 8 Horner steps; the rows above a polynomial's degree stay zero.
POOL_ROWS = ((WS_COLS + 7) // 8) * 8


@intrinsic
def _stack(typingctx, n):
    """Pointer to ``n`` float64 on the stack of the calling function (``n`` a compile-time constant)."""
    if not isinstance(n, types.IntegerLiteral):
        return None
    size = n.literal_value

    def codegen(context, builder, signature, args):
        ty = context.get_value_type(types.float64)
        return cgutils.alloca_once(builder, ty, size=ir.Constant(ir.IntType(64), size))

    return types.CPointer(types.float64)(n), codegen


def _row_start(context, builder, aty, a, ity, i):
    # The array struct of a (a C-contiguous array of type aty), its shape and strides, and the address
    # of a[i]'s first element.
    arr = context.make_array(aty)(context, builder, a)
    shape = cgutils.unpack_tuple(builder, arr.shape, aty.ndim)
    strides = cgutils.unpack_tuple(builder, arr.strides, aty.ndim)
    inner = shape[1]
    for d in shape[2:]:
        inner = builder.mul(inner, d)
    idx = context.cast(builder, i, ity, types.intp)
    return arr, shape, strides, builder.gep(arr.data, [builder.mul(idx, inner)])


def _c_array_of_rows(a, i):
    return isinstance(a, types.Array) and a.layout == "C" and a.ndim >= 2 and isinstance(i, types.Integer)


@intrinsic
def _view(typingctx, a, i):
    """``a[i]`` of a C-contiguous array ``a`` without a reference to ``a``'s memory (no meminfo): numba
    counts the references of every view it makes, with atomic operations, which in the engine's inner
    loops cost more than the work on the view. Valid while ``a`` lives (the caller holds it)."""
    if not _c_array_of_rows(a, i):
        return None
    rty = types.Array(a.dtype, a.ndim - 1, "C")

    def codegen(context, builder, signature, args):
        arr, shape, strides, data = _row_start(context, builder, a, args[0], i, args[1])
        out = context.make_array(rty)(context, builder)
        populate_array(
            out, data=data, shape=shape[1:], strides=strides[1:], itemsize=arr.itemsize, meminfo=None
        )
        return out._getvalue()

    return rty(a, i), codegen


@intrinsic
def _row_ptr(typingctx, a, i):
    """Pointer to the first element of ``a[i]`` (``a`` a C-contiguous float64 array)."""
    if not (_c_array_of_rows(a, i) and a.dtype == types.float64):
        return None

    def codegen(context, builder, signature, args):
        return _row_start(context, builder, a, args[0], i, args[1])[3]

    return types.CPointer(types.float64)(a, i), codegen


@njit(cache=True, nogil=True, inline="always")
def _plane(lw, r):
    # lw[r] for a workspace of rows of shape (WS_COLS, LANES), with that shape known at compile time:
    # constant strides, so that the inner loops address the rows with constant offsets.
    if lw.ndim != 3 or lw.shape[1] != WS_COLS or lw.shape[2] != LANES:
        raise ValueError("lw must be a lane workspace: rows of shape (WS_COLS, LANES)")
    return carray(_row_ptr(lw, r), (WS_COLS, LANES))


@njit(cache=True, nogil=True, fastmath=_FM)
def lane_taylor(lw, ls, order, mp):
    """:func:`walker.integrate.taylor_coefficients` for every lane at once (the model's accelerations
    from the same source, :mod:`walker.models.equations`, kernel parameters ``mp``): from the states in rows
    ``_LX, _LV, _LY, _LW`` of ``ls`` (``theta1 - gamma``, ``theta1'``, ``theta2``, ``theta2'`` per lane)
    fill ``lw[_X]``, ``lw[_Y]`` (shape (WS_COLS, LANES)) with the Taylor coefficients to degree
    ``order + 1``, bit for bit those of the single-point function."""
    st = carray(_stack(_TAYLOR_STACK), (20, LANES))  # 0-9: partial sums, 10: r0, 11: sin y0, 12-19: results
    X = _plane(lw, _X)
    Y = _plane(lw, _Y)
    S = _plane(lw, _S)
    C = _plane(lw, _C)
    SY = _plane(lw, _SY)
    CY = _plane(lw, _CY)
    V = _plane(lw, _V)
    W = _plane(lw, _W)
    for l in range(LANES):
        x = ls[_LX, l]
        v = ls[_LV, l]
        y = ls[_LY, l]
        w = ls[_LW, l]
        X[0, l] = x
        X[1, l] = v
        Y[0, l] = y
        Y[1, l] = w
        V[0, l] = v
        W[0, l] = w
        S[0, l] = math.sin(x)
        C[0, l] = math.cos(x)
        SY[0, l] = math.sin(y)
        CY[0, l] = math.cos(y)
    for l in range(LANES):
        v = ls[_LV, l]
        r0 = v * v - C[0, l]
        st[10, l] = r0
        st[11, l] = SY[0, l]
        X[2, l], Y[2, l] = swing_start(S[0, l], r0, SY[0, l], Y[0, l], mp)
        V[1, l] = 2.0 * X[2, l]
        W[1, l] = 2.0 * Y[2, l]
    for k in range(1, order):
        for l in range(LANES):
            C[k, l] = 0.0
            C[k + 1, l] = 0.0  # read by the phantom term below
        for m in range(10):
            for l in range(LANES):
                st[m, l] = 0.0
        # The single-point kernel's two interleaved partial sums (terms j and j + 1), per lane. For
        # odd k the last pass adds term k to the first sum, as the single-point kernel does after its
        # loop, and a phantom term k + 1 to the second: its factors C[-1], S[-1], CY[-1], SY[-1] (the
        # last rows, never written) and C[k + 1] are zero, so it adds an exact zero to a sum that
        # starts at +0 and so is never -0 -- the same value, without a separate pass for term k.
        j = 1
        for _ in range((k + 1) // 2):
            for l in range(LANES):
                jx = V[j - 1, l]
                jy = W[j - 1, l]
                syj = SY[k - j, l]
                st[0, l] += jx * C[k - j, l]
                st[1, l] += jx * S[k - j, l]
                st[2, l] += jy * CY[k - j, l]
                st[3, l] += jy * syj
                st[4, l] += C[j, l] * syj
                jx = V[j, l]
                jy = W[j, l]
                syj = SY[k - j - 1, l]
                st[5, l] += jx * C[k - j - 1, l]
                st[6, l] += jx * S[k - j - 1, l]
                st[7, l] += jy * CY[k - j - 1, l]
                st[8, l] += jy * syj
                st[9, l] += C[j + 1, l] * syj
            j += 2
        kk = k + 2
        for l in range(LANES):
            sk = (st[0, l] + st[5, l]) / k
            ck = -(st[1, l] + st[6, l]) / k
            syk = (st[2, l] + st[7, l]) / k
            xk, yk = swing_coefficient(k, sk, ck, syk, st[4, l] + st[9, l], st[10, l], st[11, l], Y[k, l], mp)
            st[12, l] = sk
            st[13, l] = ck
            st[14, l] = syk
            st[15, l] = -(st[3, l] + st[8, l]) / k
            st[16, l] = xk
            st[17, l] = yk
            st[18, l] = kk * xk
            st[19, l] = kk * yk
        # Stored row by row from the stack: one store stream per loop, which vectorizes without
        # LLVM having to prove that the rows of lw do not overlap.
        for l in range(LANES):
            S[k, l] = st[12, l]
        for l in range(LANES):
            C[k, l] = st[13, l]
        for l in range(LANES):
            SY[k, l] = st[14, l]
        for l in range(LANES):
            CY[k, l] = st[15, l]
        for l in range(LANES):
            X[k + 2, l] = st[16, l]
        for l in range(LANES):
            Y[k + 2, l] = st[17, l]
        for l in range(LANES):
            V[k + 1, l] = st[18, l]
        for l in range(LANES):
            W[k + 1, l] = st[19, l]


@njit(cache=True, nogil=True)
def lane_step_size(lw, ls, order, tol, h_max, t_max, last):
    """:func:`walker.integrate.step_size` for every lane, clipped at ``t_max`` as the single-point
    kernel clips it: the step size (time units) to ``ls[_LH]``, and ``last[l]`` whether the step
    ends at ``t_max``; bit for bit the single-point kernel's values.

    The same operations per lane as ``step_size``, in passes over the lanes: the first powers of all
    lanes, then ``h ** (order - 1)`` by numba's binary powering (the same products) as vector code,
    then the second powers where they are needed -- independent ``pow`` calls overlap, where each
    lane's chain of two dependent ones would not. A change to ``step_size`` must be made here too
    (tests/test_lanes.py compares the engine with the single-point kernel bit for bit)."""
    st = carray(_stack(_STEP_STACK), (5, LANES))  # a1, a2, h, h ** (order - 1), its running square
    X = _plane(lw, _X)
    Y = _plane(lw, _Y)
    for l in range(LANES):
        st[0, l] = order * max(abs(X[order, l]), abs(Y[order, l]))
        st[1, l] = (order + 1) * max(abs(X[order + 1, l]), abs(Y[order + 1, l]))
    for l in range(LANES):
        h = h_max
        a2 = st[1, l]
        if a2 > 0.0:
            h = min(h, (tol / a2) ** (1.0 / order))
        st[2, l] = h
    for l in range(LANES):
        st[3, l] = 1.0
        st[4, l] = st[2, l]
    e = order - 1
    while e != 0:
        if e & 1:
            for l in range(LANES):
                st[3, l] *= st[4, l]
        e >>= 1
        for l in range(LANES):
            st[4, l] *= st[4, l]
    for l in range(LANES):
        h = st[2, l]
        a1 = st[0, l]
        if a1 > 0.0 and a1 * st[3, l] > tol:
            h = min(h, (tol / a1) ** (1.0 / (order - 1)))
        h = max(h, _H_MIN)
        t = ls[_LT, l]
        end = False
        if t + h >= t_max:
            h = t_max - t
            end = True
        ls[_LH, l] = h
        last[l] = end


@njit(cache=True, nogil=True)
def lane_advance(lw, ls, n):
    """The state at the end of each lane's step: ``walker.events._poly2`` of the degree-``n``
    polynomials ``lw[_X]``, ``lw[_Y]`` at the lane's step size ``ls[_LH]`` (time units), written to rows
    ``_LXE, _LVE`` (``theta1 - gamma`` and ``theta1'``) and ``_LYE, _LWE`` (``theta2``, ``theta2'``)
    of ``ls``; unfused multiply-adds, bit for bit the single-point kernel's values."""
    acc = carray(_stack(_HORNER_STACK), (4, LANES))
    X = _plane(lw, _X)
    Y = _plane(lw, _Y)
    for l in range(LANES):
        acc[0, l] = X[n, l]
        acc[1, l] = 0.0
        acc[2, l] = Y[n, l]
        acc[3, l] = 0.0
    k = n - 1
    while k >= 3:
        # Four Horner steps per pass over the lanes: a loop body LLVM does not unroll over the lanes
        # before its loop vectorizer sees it (with one step it unrolls it, and the unrolled code
        # stays scalar).
        for l in range(LANES):
            tau = ls[_LH, l]
            p = acc[0, l]
            dp = acc[1, l]
            q = acc[2, l]
            dq = acc[3, l]
            for i in range(4):
                dp = dp * tau + p
                p = p * tau + X[k - i, l]
                dq = dq * tau + q
                q = q * tau + Y[k - i, l]
            acc[0, l] = p
            acc[1, l] = dp
            acc[2, l] = q
            acc[3, l] = dq
        k -= 4
    while k >= 0:
        for l in range(LANES):
            tau = ls[_LH, l]
            p = acc[0, l]
            acc[1, l] = acc[1, l] * tau + p
            acc[0, l] = p * tau + X[k, l]
            q = acc[2, l]
            acc[3, l] = acc[3, l] * tau + q
            acc[2, l] = q * tau + Y[k, l]
        k -= 1
    for l in range(LANES):
        ls[_LXE, l] = acc[0, l]
    for l in range(LANES):
        ls[_LVE, l] = acc[1, l]
    for l in range(LANES):
        ls[_LYE, l] = acc[2, l]
    for l in range(LANES):
        ls[_LWE, l] = acc[3, l]


@njit(cache=True, nogil=True, error_model="numpy")
def lane_heel_prepare(lw, ls, n, dt_scan, ev):
    """The phases of :func:`walker.events.locate_heelstrike` that need no root, for every lane at
    once, as for a step without the hip reaching the ground: ``event_begin`` and ``event_prepare``
    (the polynomial of ``g = 2 theta1 - theta2`` to ``lw[_G]``, rows 0 to ``n``; ``b`` is the step
    size) and the first test of ``event_scan`` from ``a = 0``. Rows of ``ev``: ``theta1`` at the
    step's start (``_VTS``), the coefficient ``X[0]`` after the shifts (``_VX0``), the bounds on
    ``|g'|`` and on the error of ``g`` (``_VSL``, ``_VGE``), and 1.0 where the scan from ``a = 0``
    finds nothing without evaluating ``g`` anywhere (``_VFAST``, else 0.0). Unfused arithmetic, bit
    for bit the scalar functions' values."""
    # Results go through the stack and are stored row by row: one store stream per loop, which LLVM
    # vectorizes without having to prove that rows of lw, ls and ev do not overlap.
    st = carray(_stack(_PREP_STACK), (12, LANES))  # slope, g_err, h ** k, g (4 rows), results (5 rows)
    X = _plane(lw, _X)
    Y = _plane(lw, _Y)
    G = _plane(lw, _G)
    for l in range(LANES):
        gam = ls[_LG, l]
        th_start = ls[_LX, l] + gam  # event_begin: X[0] + gamma, X[0] being x
        x0 = th_start - gam
        g0 = 2.0 * x0 - Y[0, l]
        g0 += 2.0 * gam
        st[0, l] = 0.0
        st[1, l] = abs(g0)
        st[2, l] = 1.0
        st[3, l] = g0
        st[7, l] = th_start
        st[8, l] = x0
    for l in range(LANES):
        G[0, l] = st[3, l]
    k = 1
    while k + 3 <= n:
        # Four coefficients per pass over the lanes, as in lane_advance (so that the lane loop is
        # vectorized, not unrolled).
        for l in range(LANES):
            h = ls[_LH, l]
            slope = st[0, l]
            g_err = st[1, l]
            hk = st[2, l]
            for i in range(4):
                gk = 2.0 * X[k + i, l] - Y[k + i, l]
                st[3 + i, l] = gk
                slope += (k + i) * abs(gk) * hk
                hk *= h
                g_err += abs(gk) * hk
            st[0, l] = slope
            st[1, l] = g_err
            st[2, l] = hk
        for i in range(4):
            for l in range(LANES):
                G[k + i, l] = st[3 + i, l]
        k += 4
    while k <= n:
        for l in range(LANES):
            gk = 2.0 * X[k, l] - Y[k, l]
            st[3, l] = gk
            hk = st[2, l]
            st[0, l] += k * abs(gk) * hk
            hk *= ls[_LH, l]
            st[1, l] += abs(gk) * hk
            st[2, l] = hk
        for l in range(LANES):
            G[k, l] = st[3, l]
        k += 1
    inf = math.inf
    for l in range(LANES):
        slope = st[0, l]
        g_err = st[1, l] * 8e-16
        b = ls[_LH, l]
        ta = 0.0
        g0 = G[0, l]
        # abs(x) < inf: math.isfinite(x), as a comparison (a select, not a branch)
        ok = (g0 != 0.0) & (G[1, l] != 0.0) & (abs(slope) < inf) & (abs(g_err) < inf)
        skip = (abs(g0) - g_err) / (slope if slope > 0.0 else 1.0) if slope > 0.0 else b - ta
        none = (not (ta < b)) | ((skip > dt_scan) & (ta + skip >= b))
        st[9, l] = slope
        st[10, l] = g_err
        st[11, l] = 1.0 if (ok & none) else 0.0
    for l in range(LANES):
        ev[_VTS, l] = st[7, l]
    for l in range(LANES):
        ev[_VX0, l] = st[8, l]
    for l in range(LANES):
        ev[_VSL, l] = st[9, l]
    for l in range(LANES):
        ev[_VGE, l] = st[10, l]
    for l in range(LANES):
        ev[_VFAST, l] = st[11, l]


@njit(cache=True, nogil=True)
def aligned_workspace(groups):
    """Zeroed lane workspaces, shape (groups, WS_ROWS, WS_COLS, LANES), starting on a 64-byte
    boundary (so does every row of LANES doubles)."""
    # Vector loads that straddle cache lines slow the recurrences down.
    size = groups * WS_ROWS * WS_COLS * LANES
    buf = np.zeros(size + 8)
    off = ((64 - buf.ctypes.data % 64) % 64) // 8
    return buf[off : off + size].reshape((groups, WS_ROWS, WS_COLS, LANES))


@njit(cache=True, nogil=True)
def _lane_poly2(P, top, st):
    # walker.events._poly2 of each lane's polynomial (a column of P) at st[0]: value to st[1],
    # derivative to st[2]. The rows of P above the degree up to top (8 k - 1) are zero: leading zero
    # coefficients leave Horner's scheme exactly as it is (0 * tau + 0 = 0), and whole blocks of 8
    # steps keep the lane loop from being unrolled before LLVM's loop vectorizer sees it.
    acc = carray(_stack(_POLY2_STACK), (2, LANES))
    for l in range(LANES):
        acc[0, l] = 0.0
        acc[1, l] = 0.0
    for k in range(top, 6, -8):
        for l in range(LANES):
            tau = st[0, l]
            p = acc[0, l]
            dp = acc[1, l]
            for i in range(8):
                dp = dp * tau + p
                p = p * tau + P[k - i, l]
            acc[0, l] = p
            acc[1, l] = dp
    for l in range(LANES):
        st[1, l] = acc[0, l]
    for l in range(LANES):
        st[2, l] = acc[1, l]


@njit(cache=True, nogil=True, error_model="numpy")
def lane_refine(P, n, lo_in, hi_in, flo_in, fhi_in, m, out):
    """:func:`walker.events.refine_from` for the first ``m`` lanes at once: the root of each lane's
    polynomial (column ``l`` of ``P``, shape (POOL_ROWS, LANES), degree ``n``, zero above it) in
    ``[lo_in[l], hi_in[l]]`` where it takes the values ``flo_in[l]``, ``fhi_in[l]``; written to
    ``out[l]``, bit for bit the scalar function's result. The Newton iterations run in lockstep, each
    lane frozen once it has converged (``newton_update``'s branches become selects here, so the
    Newton quotient is computed whatever the derivative: ``error_model="numpy"`` lets a division by
    zero give inf, which the select then discards, instead of raising)."""
    st = carray(_stack(_REFINE_STACK), (8, LANES))  # t, f, f', lo, hi, flo, done
    top = ((n + 8) // 8) * 8 - 1
    for l in range(LANES):
        st[0, l] = secant_start(lo_in[l], hi_in[l], flo_in[l], fhi_in[l])
        st[3, l] = lo_in[l]
        st[4, l] = hi_in[l]
        st[5, l] = flo_in[l]
        st[6, l] = 0.0 if l < m else 1.0
    for _ in range(NEWTON_MAX):
        left = 0.0
        for l in range(LANES):
            left += 1.0 - st[6, l]
        if left == 0.0:
            break
        _lane_poly2(P, top, st)
        for l in range(LANES):
            t = st[0, l]
            f = st[1, l]
            df = st[2, l]
            lo = st[3, l]
            hi = st[4, l]
            flo = st[5, l]
            same = (f > 0.0) == (flo > 0.0)
            lo2 = t if same else lo
            flo2 = f if same else flo
            hi2 = hi if same else t
            mid = 0.5 * (lo2 + hi2)
            q = t - f / df
            tn = q if df != 0.0 else mid
            tn = tn if (lo2 <= tn and tn <= hi2) else mid
            at = abs(t)
            conv = abs(tn - t) <= 2e-16 * (at if at > 1.0 else 1.0)  # max(1, |t|) as a select
            zero = f == 0.0
            keep = st[6, l] != 0.0
            st[0, l] = t if (keep or zero) else tn
            st[3, l] = lo if keep else lo2
            st[4, l] = hi if keep else hi2
            st[5, l] = flo if keep else flo2
            st[6, l] = 1.0 if (keep or zero or conv) else 0.0
    for l in range(LANES):
        out[l] = st[0, l]


@njit(cache=True, nogil=True)
def lane_value(P, n, tau_in, out):
    """``walker.events._poly`` of each lane's polynomial (column of ``P`` as in :func:`lane_refine`)
    at ``tau_in[l]``, written to ``out[l]``."""
    st = carray(_stack(_REFINE_STACK), (8, LANES))
    for l in range(LANES):
        st[0, l] = tau_in[l]
    _lane_poly2(P, ((n + 8) // 8) * 8 - 1, st)
    for l in range(LANES):
        out[l] = st[1, l]
