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
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.numpy_support import carray

from .events import NEWTON_MAX, secant_start
from .integrate import _C, _CY, _FM, _S, _SY, _V, _W, _X, _Y, WS_COLS, WS_ROWS

__all__ = [
    "LANES",
    "POOL_ROWS",
    "lane_taylor",
    "lane_advance",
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

_TAYLOR_STACK = 20 * LANES
_HORNER_STACK = 4 * LANES
_REFINE_STACK = 8 * LANES
_POLY2_STACK = 2 * LANES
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


@njit(cache=True, nogil=True, fastmath=_FM)
def lane_taylor(lw, ls, order):
    """:func:`walker.integrate.taylor_coefficients` for every lane at once: from the states in rows
    ``_LX, _LV, _LY, _LW`` of ``ls`` (``theta1 - gamma``, ``theta1'``, ``theta2``, ``theta2'`` per lane)
    fill ``lw[_X]``, ``lw[_Y]`` (shape (WS_COLS, LANES)) with the Taylor coefficients to degree
    ``order + 1``, bit for bit those of the single-point function."""
    st = carray(_stack(_TAYLOR_STACK), (20, LANES))  # 0-9: partial sums, 10: r0, 11: sin y0, 12-19: results
    X = lw[_X]
    Y = lw[_Y]
    S = lw[_S]
    C = lw[_C]
    SY = lw[_SY]
    CY = lw[_CY]
    V = lw[_V]
    W = lw[_W]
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
        X[2, l] = 0.5 * S[0, l]
        Y[2, l] = 0.5 * (S[0, l] + r0 * SY[0, l])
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
        inv = 1.0 / ((k + 1) * (k + 2))
        kk = k + 2
        for l in range(LANES):
            sk = (st[0, l] + st[5, l]) / k
            ck = -(st[1, l] + st[6, l]) / k
            syk = (st[2, l] + st[7, l]) / k
            q = st[10, l] * syk - 3.0 * ((st[4, l] + st[9, l]) + ck * st[11, l])
            xk = sk * inv
            yk = (sk + q) * inv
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
def lane_advance(lw, ls, n):
    """The state at the end of each lane's step: ``walker.events._poly2`` of the degree-``n``
    polynomials ``lw[_X]``, ``lw[_Y]`` at the lane's step size ``ls[_LH]`` (time units), written to rows
    ``_LXE, _LVE`` (``theta1 - gamma`` and ``theta1'``) and ``_LYE, _LWE`` (``theta2``, ``theta2'``)
    of ``ls``; unfused multiply-adds, bit for bit the single-point kernel's values."""
    acc = carray(_stack(_HORNER_STACK), (4, LANES))
    X = lw[_X]
    Y = lw[_Y]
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
