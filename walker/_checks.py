"""The argument checks of walker's public functions, one of each: a real number, a positive number, an
integer, a slope, a slope noise, a seed, a step cap, a point and an array of points of T(H), a boolean
mask, integrator settings. Each returns the value converted (float, int, ``numpy.uint64``, arrays)
or raises a one-line ``ValueError`` naming the argument and what it allows."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "SLOPE_MIN",
    "SLOPE_MAX",
    "SIGMA_MAX",
    "N_MAX",
    "real",
    "positive",
    "integer",
    "gamma",
    "sigma",
    "seed",
    "n_max",
    "real_array",
    "point",
    "points",
    "mask",
    "labels",
    "step_counts",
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


def positive(name: str, value, hi: float | None = None) -> float:
    """``value`` as a finite float ``> 0`` (and ``<= hi`` when given; bools and non-numbers refused)."""
    bound = "" if hi is None else f" and <= {hi:g}"
    if not _is_real(value) or not (math.isfinite(float(value)) and float(value) > 0.0):
        raise ValueError(f"{name} must be a positive finite number{bound}, got {value!r}")
    if hi is not None and float(value) > hi:
        raise ValueError(f"{name} must be a positive finite number{bound}, got {value!r}")
    return float(value)


def integer(name: str, value, lo: int, hi: int | None = None) -> int:
    """``value`` as an int >= ``lo`` (and <= ``hi`` when given; bools and non-integral numbers
    refused)."""
    if hi is not None:
        if not _is_int(value) or not lo <= value <= hi:
            raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    elif not _is_int(value) or value < lo:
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


def describe(value) -> str:
    """``value`` for a one-line message: an array by its shape and dtype (its repr can run over many
    lines), anything else by a repr cut to one short line."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} and dtype {value.dtype}"
    text = repr(value)
    return text if len(text) <= 80 and "\n" not in text else f"{type(value).__name__} {text[:60]!r}..."


def real_array(name: str, value, what: str) -> np.ndarray:
    """``value`` as a float array (a copy), refused unless it holds real numbers only; ``what`` says
    in the message what ``name`` must be."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {describe(value)}") from None
    if np.asarray(value).dtype.kind not in "biuf":
        raise ValueError(f"{name} must be {what}, got {describe(value)}")
    return arr


def point(name: str, value, *, rows: bool = False) -> np.ndarray:
    """``value`` as a finite point ``(theta1, theta1')``: a float array of shape ``(2,)``. With
    ``rows``, a ``(k, 2)`` array (``k >= 1``: the points of an orbit) is accepted too, and its first
    row returned."""
    what = "a finite point (theta1, theta1')" + (" or a (k, 2) array of them, k >= 1" if rows else "")
    z = real_array(name, value, what)
    if rows and z.ndim == 2 and z.shape[0] >= 1 and z.shape[1] == 2:
        z = z[0]
    if z.shape != (2,) or not np.all(np.isfinite(z)):
        raise ValueError(f"{name} must be {what}, got {describe(value)}")
    return z


def points(name: str, value, *, finite: bool = True) -> np.ndarray:
    """``value`` as an ``(m, 2)`` float array of points ``(theta1, theta1')`` (a copy; one point of
    shape ``(2,)`` is taken as ``m = 1``; ``m = 0`` allowed); all finite unless ``finite=False``."""
    what = "an (m, 2) array of points (theta1, theta1')" + (", all finite" if finite else "")
    z = real_array(name, value, what)
    if z.shape == (2,):
        z = z.reshape(1, 2)
    if z.ndim != 2 or z.shape[1] != 2 or (finite and not np.all(np.isfinite(z))):
        raise ValueError(f"{name} must be {what}, got {describe(value)}")
    return z


def mask(name: str, value) -> np.ndarray:
    """``value`` as a boolean numpy array (any shape). Only boolean arrays are masks: a float array
    with NaN would count NaN as inside."""
    arr = np.asarray(value)
    if arr.dtype != np.bool_:
        raise ValueError(f"{name} must be a boolean array, got dtype {arr.dtype}")
    return arr


def labels(name: str, value) -> np.ndarray:
    """``value`` as a 2-D numpy array of integer or boolean labels (floats refused: NaN is no label)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "biu":
        raise ValueError(f"{name} must be a 2-D array of integer or boolean labels, got dtype {arr.dtype}")
    if arr.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array of integer or boolean labels, got shape {arr.shape}")
    return arr


def step_counts(steps, in_basin, *, ndim: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(steps, in_basin)`` as an integer array of step counts >= 0 (of ``ndim`` dimensions when
    given) and a boolean mask of its shape; ValueError (one line) naming the argument otherwise."""
    steps = np.asarray(steps)
    if steps.dtype.kind not in "iu" or (ndim is not None and steps.ndim != ndim):
        dims = f"{ndim}-D " if ndim is not None else ""
        raise ValueError(f"steps must be a {dims}integer array of step counts, got {describe(steps)}")
    if steps.size and steps.min() < 0:
        raise ValueError(f"steps must be step counts >= 0, got a count of {steps.min()}")
    in_basin = mask("in_basin", in_basin)
    if in_basin.shape != steps.shape:
        raise ValueError(f"in_basin must have the shape of steps {steps.shape}, got {in_basin.shape}")
    return steps, in_basin
