"""The argument checks of walker's public functions, one of each: a real number, an integer, a slope,
a slope noise, a seed, a step cap. Each returns the value converted (float, int, ``numpy.uint64``)
or raises ``ValueError`` naming the argument and what it allows."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "SLOPE_MIN",
    "SLOPE_MAX",
    "SIGMA_MAX",
    "N_MAX",
    "real",
    "integer",
    "gamma",
    "sigma",
    "seed",
    "n_max",
]

# Slopes (rad) the model is defined for: a walker on a slope of 0.1 rad or more, or a flat or uphill
# one, is outside every result of the paper and of this package.
SLOPE_MIN = 0.0
SLOPE_MAX = 0.1
# The largest slope noise (rad, standard deviation) rough terrain accepts: far beyond any walker's
# survival, so only a mistake reaches it.
SIGMA_MAX = 1.0
# Step counts are int16.
N_MAX = 32767


def _is_int(value) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer))


def _is_real(value) -> bool:
    return _is_int(value) or isinstance(value, (float, np.floating))


def real(name: str, value) -> float:
    """``value`` as a finite float (bools and non-numbers refused)."""
    if not _is_real(value):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def integer(name: str, value, lo: int) -> int:
    """``value`` as an int >= ``lo`` (bools and non-integral numbers refused)."""
    if not _is_int(value) or value < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}")
    return int(value)


def gamma(value) -> float:
    """The slope ``value`` (rad) as a float in ``(SLOPE_MIN, SLOPE_MAX)``."""
    if not _is_real(value):
        raise ValueError(f"gamma must be a real number in (0, 0.1), got {value!r}")
    g = float(value)
    if not (math.isfinite(g) and SLOPE_MIN < g < SLOPE_MAX):
        raise ValueError(f"gamma must be a finite slope in (0, 0.1), got {value!r}")
    return g


def sigma(value) -> float:
    """The slope noise ``value`` (rad, standard deviation) as a float in ``[0, SIGMA_MAX]``."""
    if not _is_real(value):
        raise ValueError(f"sigma must be a real number in [0, {SIGMA_MAX:g}], got {value!r}")
    s = float(value)
    if not (math.isfinite(s) and 0.0 <= s <= SIGMA_MAX):
        raise ValueError(f"sigma must be finite and in [0, {SIGMA_MAX:g}], got {value!r}")
    return s


def seed(value) -> np.uint64:
    """The random key ``value`` as a ``numpy.uint64`` (an integer in ``[0, 2^64)``)."""
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, np.integer))
        or not 0 <= value < 2**64
    ):
        raise ValueError(f"seed must be an integer in [0, 2^64), got {value!r}")
    return np.uint64(int(value))


def n_max(value) -> int:
    """The step cap ``value`` as an int in ``[1, N_MAX]``."""
    if isinstance(value, (bool, np.bool_)) or not (
        isinstance(value, (int, np.integer)) and 1 <= value <= N_MAX
    ):
        raise ValueError(f"n_max must be an integer in [1, {N_MAX}], got {value!r}")
    return int(value)
