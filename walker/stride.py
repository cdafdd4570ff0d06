"""The stride map S = T o U on T(H) and step counting over whole grids.

Scalar kernels (``nogil`` numba functions) plus array drivers with numpy broadcasting. Two drivers
count steps: :func:`count_steps_serial` runs in the calling thread and releases the GIL (use it
inside dask tasks, one level of parallelism: dask's threads), :func:`count_steps` uses numba
``prange`` across cores (use it directly, or with dask's synchronous scheduler) -- never both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from ._checks import gamma as _check_gamma
from ._checks import n_max as _check_n_max
from ._jit import njit, prange
from .capture import NO_CAPTURE, CaptureIndex, capture_index, captured
from .integrate import (
    DEFAULT_DT_SCAN,
    DEFAULT_H_MAX,
    DEFAULT_ORDER,
    DEFAULT_T_MAX,
    DEFAULT_TOL,
    FALL_NONE,
    MAX_ORDER,
    WS_COLS,
    WS_ROWS,
    integrate_step,
)
from .lanes import count_lanes, count_lanes_parallel, parallel_blocks
from .model import jump

__all__ = [
    "IntegratorSettings",
    "DEFAULT_SETTINGS",
    "COUNTING_SETTINGS",
    "stride",
    "heelstrike",
    "count_steps",
    "count_steps_serial",
    "orbit",
    "ORBIT_N_MAX",
    "check_settings",
]


@dataclass(frozen=True)
class IntegratorSettings:
    """Accuracy knobs of the Taylor integrator.

    ``order``: Taylor order (2..40); ``tol``: absolute bound on the last Taylor terms per step,
    which sets the step size; ``h_max``: largest step (time units); ``t_max``: a step that has not
    hit the ground by then is a fall (``FALL_TIMEOUT``); ``dt_scan``: longest sub-interval on which
    the heelstrike function is scanned for sign changes and extrema.
    """

    order: int = DEFAULT_ORDER
    tol: float = DEFAULT_TOL
    h_max: float = DEFAULT_H_MAX
    t_max: float = DEFAULT_T_MAX
    dt_scan: float = DEFAULT_DT_SCAN

    def __post_init__(self):
        if not (isinstance(self.order, (int, np.integer)) and 2 <= self.order <= MAX_ORDER):
            raise ValueError(f"integrator order must be an integer in [2, {MAX_ORDER}]")
        for name in ("tol", "h_max", "t_max", "dt_scan"):
            val = getattr(self, name)
            if isinstance(val, bool) or not (
                isinstance(val, (int, float)) and math.isfinite(val) and val > 0
            ):
                raise ValueError(f"integrator {name} must be a positive finite number, got {val!r}")

    def args(self):
        return (
            int(self.order),
            float(self.tol),
            float(self.h_max),
            float(self.t_max),
            float(self.dt_scan),
        )


DEFAULT_SETTINGS = IntegratorSettings()

# The settings for step counting (count_steps over grids: the pipeline's steps stage), named apart
# so that counting could be switched to a cheaper integrator without touching orbits and multipliers.
# They are the defaults: on the 1024^2 rotated window at gamma 0.011, 0.016, 0.0178 and 0.019 (with
# the pipeline's capture) every looser tolerance tried changed the counts of some points, where a
# much tighter integrator sides with the default (docs/NUMERICS.md, "Settings for counting").
COUNTING_SETTINGS = DEFAULT_SETTINGS


def check_settings(value):
    """``value``: None (the defaults) or an :class:`IntegratorSettings`, returned as is; ValueError
    (one line) otherwise."""
    if value is not None and not isinstance(value, IntegratorSettings):
        raise ValueError(
            f"settings must be a walker.IntegratorSettings or None, got {_checks.describe(value)}"
        )
    return value


def _settings(settings, t_max):
    s = DEFAULT_SETTINGS if check_settings(settings) is None else settings
    if t_max is not None:
        s = IntegratorSettings(s.order, s.tol, s.h_max, _checks.positive("t_max", t_max), s.dt_scan)
    return s


def _check_points(theta1, dtheta1):
    for name, val in (("theta1", theta1), ("dtheta1", dtheta1)):
        arr = np.asarray(val)
        if arr.dtype.kind not in "biuf":
            raise ValueError(f"{name} must be real numbers, got dtype {arr.dtype}")
    a, b = np.asarray(theta1, dtype=float), np.asarray(dtheta1, dtype=float)
    shape = np.broadcast_shapes(a.shape, b.shape)
    # Materialized, not np.broadcast_arrays' views: numpy flags those "warn on write", numba's typeof
    # reads the flag and numpy warns (FutureWarning: a future numpy makes such views read-only,
    # which numba would type, and compile for, apart).
    a, b = (x if x.shape == shape else np.broadcast_to(x, shape).copy() for x in (a, b))
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("theta1 and dtheta1 must be finite (NaN or inf given)")
    return a, b


@njit(cache=True, nogil=True)
def _stride_one(theta1, dtheta1, gamma, order, tol, h_max, t_max, dt_scan, ws):
    th1m, d1m, _, _, t, cause = integrate_step(theta1, dtheta1, gamma, order, tol, h_max, t_max, dt_scan, ws)
    if cause != FALL_NONE:
        return np.nan, np.nan, t, cause
    th1p, d1p, _, _ = jump(th1m, d1m)
    return th1p, d1p, t, cause


@njit(cache=True, nogil=True)
def _stride_many(th, dth, gamma, order, tol, h_max, t_max, dt_scan, out_th, out_dth, out_t, out_f):
    ws = np.zeros((WS_ROWS, WS_COLS))
    for i in range(th.size):
        a, b, t, f = _stride_one(th[i], dth[i], gamma, order, tol, h_max, t_max, dt_scan, ws)
        out_th[i] = a
        out_dth[i] = b
        out_t[i] = t
        out_f[i] = f


@njit(cache=True, nogil=True)
def _heelstrike_many(th, dth, gamma, order, tol, h_max, t_max, dt_scan, out, out_t, out_f):
    ws = np.zeros((WS_ROWS, WS_COLS))
    for i in range(th.size):
        a, b, c, d, t, f = integrate_step(th[i], dth[i], gamma, order, tol, h_max, t_max, dt_scan, ws)
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
        out[i, 3] = d
        out_t[i] = t
        out_f[i] = f


def _stride_inputs(theta1, dtheta1, gamma, settings, t_max):
    """The checked slope, the broadcast shape, the flat start arrays, the settings and the flat
    outputs (next theta1, theta1', step time: float64; fall: int8) of a stride kernel call."""
    gamma = _check_gamma(gamma)
    a, b = _check_points(theta1, dtheta1)
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    out = (np.empty(fa.size), np.empty(fa.size), np.empty(fa.size), np.empty(fa.size, dtype=np.int8))
    return gamma, a.shape, fa, fb, _settings(settings, t_max), out


def stride(theta1, dtheta1, gamma, *, t_max=None, settings=None):
    """One step of the Poincare map S = T o U on T(H).

    **Arguments**: ``theta1``, ``dtheta1``: post-impact stance angle (rad) and rate (rad per unit
    time sqrt(l/g)); arrays broadcast together, scalars accepted. ``gamma``: slope (rad, in (0, 0.1)).
    ``t_max``: time limit for the step (overrides ``settings.t_max``).

    **Returns** ``(theta1_next, dtheta1_next, step_time, fall)`` with the broadcast shape:
    the next point of T(H) (NaN where the walker fell), the duration of the step (or the time at
    which the fall was decided; 0 for decisions at t = 0), and the cause code (int8, 0 = stepped; see
    ``walker.FALL_CAUSES``). Points with ``theta1 <= 0`` are not on T(H): ``fall == FALL_INVALID``.
    Raises ``ValueError`` for non-finite inputs or ``gamma`` outside (0, 0.1).
    """
    gamma, shape, fa, fb, s, (o1, o2, ot, of) = _stride_inputs(theta1, dtheta1, gamma, settings, t_max)
    _stride_many(fa, fb, gamma, *s.args(), o1, o2, ot, of)
    res = (o1.reshape(shape), o2.reshape(shape), ot.reshape(shape), of.reshape(shape))
    if shape == ():
        return float(res[0]), float(res[1]), float(res[2]), int(res[3])
    return res


def heelstrike(theta1, dtheta1, gamma, *, t_max=None, settings=None):
    """The flow U from T(H) to H: the pre-impact state of the first admissible heelstrike.

    **Returns** ``(state, step_time, fall)``: ``state`` has shape ``(..., 4)`` in the order
    ``(theta1-, theta1'-, theta2-, theta2'-)`` (where the walker fell: the state at which the fall
    was decided, NaN for decisions at t = 0), ``step_time`` and ``fall`` as in :func:`stride`.
    """
    gamma = _check_gamma(gamma)
    a, b = _check_points(theta1, dtheta1)
    s = _settings(settings, t_max)
    shape = a.shape
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    out = np.empty((fa.size, 4))
    ot = np.empty(fa.size)
    of = np.empty(fa.size, dtype=np.int8)
    _heelstrike_many(fa, fb, gamma, *s.args(), out, ot, of)
    return out.reshape(shape + (4,)), ot.reshape(shape), of.reshape(shape)


@njit(cache=True, nogil=True)
def _count_one(th, dth, gamma, n_max, order, tol, h_max, t_max, dt_scan, ws, cap):
    # cap: a walker.capture.CaptureIndex; an orbit that enters one of its regions is counted as
    # walking n_max steps, its end state being the point the index gives.
    steps = 0
    cause = FALL_NONE
    while steps < n_max:
        a, b, t, f = _stride_one(th, dth, gamma, order, tol, h_max, t_max, dt_scan, ws)
        if f != FALL_NONE:
            cause = f
            break
        th = a
        dth = b
        steps += 1
        k = captured(th, dth, steps, n_max, cap)
        if k >= 0:
            return n_max, cap.points[k, 0], cap.points[k, 1], FALL_NONE
    return steps, th, dth, cause


@njit(cache=True, nogil=True)
def _count_serial(th, dth, gamma, n_max, order, tol, h_max, t_max, dt_scan, cap, o_s, o_th, o_dth, o_f):
    ws = np.zeros((WS_ROWS, WS_COLS))
    for i in range(th.size):
        s, a, b, f = _count_one(th[i], dth[i], gamma, n_max, order, tol, h_max, t_max, dt_scan, ws, cap)
        o_s[i] = s
        o_th[i] = a
        o_dth[i] = b
        o_f[i] = f


@njit(cache=True, nogil=True, parallel=True)
def _count_parallel(
    th, dth, gamma, n_max, order, tol, h_max, t_max, dt_scan, cap, o_s, o_th, o_dth, o_f, nblocks
):
    # Points of the basin cost n_max strides and cluster in space: interleave the points over many
    # blocks so that every thread gets a fair share of them.
    n = th.size
    for blk in prange(nblocks):
        ws = np.zeros((WS_ROWS, WS_COLS))
        for i in range(blk, n, nblocks):
            s, a, b, f = _count_one(th[i], dth[i], gamma, n_max, order, tol, h_max, t_max, dt_scan, ws, cap)
            o_s[i] = s
            o_th[i] = a
            o_dth[i] = b
            o_f[i] = f


def _capture_args(capture, n_max):
    """``capture`` (None, ``(points, radius)`` or ``(points, radius, periodic)``) as the kernels'
    :class:`walker.capture.CaptureIndex`."""
    if capture is None:
        return NO_CAPTURE
    if isinstance(capture, CaptureIndex):  # built once for many calls (a grid's tiles)
        if capture.dims[2] == 0 and capture.dims[3] > capture.points.shape[0] - n_max + 1:
            raise ValueError("this capture index of samples was built for a smaller n_max")
        return capture
    if not (isinstance(capture, (tuple, list)) and len(capture) in (2, 3)):
        raise ValueError("capture must be (points, radius) or (points, radius, periodic)")
    periodic = True if len(capture) == 2 else capture[2]
    if not isinstance(periodic, (bool, np.bool_)):
        raise ValueError(f"capture's periodic flag must be a bool, got {periodic!r}")
    return capture_index(capture[0], capture[1], bool(periodic), n_max)


_KERNELS = ("lanes", "scalar")
_NO_INDEX = np.zeros(0, dtype=np.uint64)


def _count(theta1, dtheta1, gamma, n_max, t_max, settings, parallel, capture=None, kernel="lanes"):
    gamma = _check_gamma(gamma)
    n_max = _check_n_max(n_max)
    if kernel not in _KERNELS:
        raise ValueError(f"kernel must be one of {_KERNELS}, got {kernel!r}")
    cap = _capture_args(capture, n_max)
    a, b = _check_points(theta1, dtheta1)
    s = _settings(settings, t_max)
    shape = a.shape
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    o_s = np.empty(fa.size, dtype=np.int16)
    o_th, o_dth = np.empty(fa.size), np.empty(fa.size)
    o_f = np.empty(fa.size, dtype=np.int8)
    out = (o_s, o_th, o_dth, o_f)
    if kernel == "lanes":
        args = (fa, fb, _NO_INDEX, gamma, 0.0, np.uint64(0), n_max, *s.args(), cap, *out)
        if parallel:
            import numba

            count_lanes_parallel(*args, parallel_blocks(fa.size, numba.get_num_threads()))
        else:
            count_lanes(args[0], args[1], args[2], 0, 1, *args[3:])
    elif parallel:
        import numba

        nblocks = max(1, min(fa.size, 64 * numba.get_num_threads()))
        _count_parallel(fa, fb, gamma, n_max, *s.args(), cap, *out, nblocks)
    else:
        _count_serial(fa, fb, gamma, n_max, *s.args(), cap, *out)
    res = (o_s.reshape(shape), o_th.reshape(shape), o_dth.reshape(shape), o_f.reshape(shape))
    if shape == ():
        return int(res[0]), float(res[1]), float(res[2]), int(res[3])
    return res


def count_steps(
    theta1, dtheta1, gamma, n_max, *, t_max=None, settings=None, parallel=True, capture=None, kernel="lanes"
):
    """Steps taken from each point of T(H) before falling, capped at ``n_max``.

    **Arguments** as :func:`stride`; ``n_max``: cap (1..32767); ``parallel``: numba threads over
    points (``numba.set_num_threads`` controls how many) -- pass ``False`` inside an already parallel
    context (dask threads).

    **Returns** ``(steps, theta1_end, dtheta1_end, fall)``: ``steps`` (int16, 0..n_max; the point
    is in D when >= 1 and in S^-n(D) when >= n + 1); the last point of T(H) reached (where the
    failing step started, or the point after ``n_max`` steps), and the cause of the fall (int8; 0
    where the walker was still walking after ``n_max`` steps).

    ``capture=(orbit_points, radius)`` decides the basin early: ``orbit_points`` (shape (p, 2)) are
    the points of a *stable* period-p orbit of S, and an orbit that comes within ``radius`` of one of
    them (Euclidean, in (theta1, theta1')) is counted as walking ``n_max`` steps; its end state is
    then the orbit point at the phase it would reach after ``n_max`` steps (within ``radius``). This
    is exact for ``steps`` as long as the ball lies inside the orbit's basin (choose ``radius`` well
    inside the region where S is contracting: see ``walker.capture_radius``); ``None`` (default) is
    the paper's plain rule. ``capture=(samples, radius, False)``: ``samples`` are consecutive points
    of one orbit on a chaotic attractor, and an orbit within ``radius`` of one of them is counted as
    walking (a measured approximation, not exact: :mod:`walker.capture`). A
    :class:`walker.capture.CaptureIndex` (``walker.capture_index``) may be passed instead of the
    tuple, to build the lookup once for many calls.

    ``kernel``: ``"lanes"`` (default) advances ``walker.lanes.LANES`` points in lockstep
    (:mod:`walker.lanes`); ``"scalar"`` runs the single-point kernel, point after point. Both give
    the same results bit for bit; the choice is there for benchmarks and cross-checks.
    """
    return _count(theta1, dtheta1, gamma, n_max, t_max, settings, parallel, capture, kernel)


def count_steps_serial(
    theta1, dtheta1, gamma, n_max, *, t_max=None, settings=None, capture=None, kernel="lanes"
):
    """:func:`count_steps` in the calling thread (GIL released): the kernel for dask tasks."""
    return _count(theta1, dtheta1, gamma, n_max, t_max, settings, False, capture, kernel)


@njit(cache=True, nogil=True)
def _orbit(th, dth, gamma, n, order, tol, h_max, t_max, dt_scan, out, out_t):
    ws = np.zeros((WS_ROWS, WS_COLS))
    out[0, 0] = th
    out[0, 1] = dth
    for k in range(n):
        a, b, t, f = _stride_one(th, dth, gamma, order, tol, h_max, t_max, dt_scan, ws)
        out_t[k] = t
        if f != FALL_NONE:
            return k, f
        th = a
        dth = b
        out[k + 1, 0] = th
        out[k + 1, 1] = dth
    return n, FALL_NONE


# The longest orbit one call computes (steps; 160 MB of points), and the steps one kernel call takes:
# between chunks control returns to Python, so that Ctrl-C stops a long orbit within a second or so.
ORBIT_N_MAX = 10_000_000
_ORBIT_CHUNK = 4096


def orbit(theta1, dtheta1, gamma, n, *, t_max=None, settings=None):
    """Iterate S ``n`` times from one point (``0 <= n <= ORBIT_N_MAX = 10^7``).

    **Returns** ``(points, step_times, fall)``: ``points`` of shape ``(k + 1, 2)`` with
    ``(theta1, theta1')`` on T(H) for the ``k <= n`` steps taken, their durations (length ``k``),
    and the cause code of the fall that stopped it (0 if all ``n`` steps were taken).
    """
    gamma = _check_gamma(gamma)
    th, dth = _check_points(theta1, dtheta1)
    if th.shape != ():
        raise ValueError("orbit takes a single starting point")
    n = _checks.integer("n", n, 0, ORBIT_N_MAX)
    s = _settings(settings, t_max)
    out = np.full((n + 1, 2), np.nan)
    out_t = np.full(n, np.nan)
    done, f = 0, FALL_NONE
    out[0] = float(th), float(dth)
    while done < n:
        m = min(_ORBIT_CHUNK, n - done)
        # the kernel writes its start again (the same values) at row 0 of its slice
        k, f = _orbit(out[done, 0], out[done, 1], gamma, m, *s.args(), out[done : done + m + 1], out_t[done:])
        done += k
        if f != FALL_NONE:
            break
    return out[: done + 1], out_t[:done], int(f)
