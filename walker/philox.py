"""Counter-based random slopes for rough terrain: Philox4x64-10 and the truncated normal draw.

See :mod:`walker.noise` for the model and the stream layout; the generator is the Philox4x64-10 of
Salmon et al. (2011), the variant ``numpy.random.Philox`` implements, so the tests check it against
numpy's raw output bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from ._checks import SLOPE_MAX, SLOPE_MIN
from ._jit import njit

__all__ = ["MAX_ATTEMPTS", "philox4x64", "slope_draw"]

MAX_ATTEMPTS = 1 << 20

_M0 = np.uint64(0xD2E7470EE14C6C93)
_M1 = np.uint64(0xCA5A826395121157)
_W0 = np.uint64(0x9E3779B97F4A7C15)
_W1 = np.uint64(0xBB67AE8584CAA73B)
_U11 = np.uint64(11)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_TWO_M53 = 1.0 / 9007199254740992.0
_TWO_PI = 2.0 * math.pi


@intrinsic
def _mulhilo(typingctx, a, b):
    """High and low 64-bit words of the 128-bit product of two uint64 (one multiply instruction)."""
    if not (isinstance(a, types.Integer) and isinstance(b, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        i128 = ir.IntType(128)
        p = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        hi = builder.trunc(builder.lshr(p, ir.Constant(i128, 64)), ir.IntType(64))
        lo = builder.trunc(p, ir.IntType(64))
        return context.make_tuple(builder, signature.return_type, (hi, lo))

    return types.UniTuple(types.uint64, 2)(types.uint64, types.uint64), codegen


@njit(cache=True, nogil=True)
def philox4x64(c0, c1, c2, c3, k0, k1):
    """Philox4x64-10 of the counter ``(c0, c1, c2, c3)`` under the key ``(k0, k1)`` (all uint64):
    returns the block's four uint64 words. ``numpy.random.Philox(counter=c, key=k)`` returns the
    block of counter ``c + 1`` first (it increments before it encrypts)."""
    for r in range(10):
        if r > 0:
            k0 = k0 + _W0
            k1 = k1 + _W1
        hi0, lo0 = _mulhilo(_M0, c0)
        hi1, lo1 = _mulhilo(_M1, c2)
        c0, c1, c2, c3 = hi1 ^ c1 ^ k0, lo1, hi0 ^ c3 ^ k1, lo0
    return c0, c1, c2, c3


@njit(cache=True, nogil=True)
def slope_draw(gamma, sigma, key, index, step):
    """The slope (rad) of step ``step`` of the start with stream index ``index`` under seed ``key``
    (see the module docstring): exactly ``gamma`` when ``sigma == 0``."""
    if sigma == 0.0:
        return gamma
    i = np.uint64(index)
    k = np.uint64(step)
    k0 = np.uint64(key)
    for a in range(MAX_ATTEMPTS):
        w0, w1, _, _ = philox4x64(i, k, np.uint64(a), _ZERO, k0, _ZERO)
        u1 = float((w0 >> _U11) + _ONE) * _TWO_M53
        u2 = float(w1 >> _U11) * _TWO_M53
        g = gamma + sigma * (math.sqrt(-2.0 * math.log(u1)) * math.cos(_TWO_PI * u2))
        if SLOPE_MIN < g < SLOPE_MAX:
            return g
    return gamma
