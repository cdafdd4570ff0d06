"""The stride map S = T o U on T(H) and step counting over whole grids.

Scalar kernels (``nogil`` numba functions) plus array drivers with numpy broadcasting. Two drivers
count steps: :func:`count_steps_serial` runs in the calling thread and releases the GIL (use it
inside dask tasks, one level of parallelism: dask's threads), :func:`count_steps` uses numba
``prange`` across cores (use it directly, or with dask's synchronous scheduler) -- never both.
"""

from __future__ import annotations

import numpy as np

from . import _checks
from ._checks import n_max as _check_n_max
from .capture import NO_CAPTURE, CaptureIndex, capture_index
from .feedback import energy_target
from .integrate import (
    COUNTING_SETTINGS,
    DEFAULT_SETTINGS,
    FALL_NONE,
    IntegratorSettings,
    check_settings,
)
from .lanes import count_lanes, count_lanes_parallel, parallel_blocks
from .models import check_model
from .stride_kernels import count_parallel, count_serial, heelstrike_many, orbit_kernel, stride_many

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
    "kernel_model",
]


def kernel_model(model, gamma, settings=None):
    """``(model, gamma, mp)``: the checked model (None: the paper's), the slope checked against the
    model's range, and the kernels' parameter tuple at that slope (the feedback's target energy
    resolved where the model has one: :func:`walker.feedback.energy_target`)."""
    model = check_model(model)
    gamma = model.check_gamma(gamma)
    e = energy_target(model, gamma, settings) if model.feedback else 0.0
    return model, gamma, model.kernel_params(e)


def _check_gamma(gamma, model=None):
    """The slope checked for ``model`` (None: the paper's)."""
    return check_model(model).check_gamma(gamma)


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


def _stride_inputs(theta1, dtheta1, gamma, settings, t_max, model=None):
    """The checked slope, the model's kernel parameters, the broadcast shape, the flat start arrays,
    the settings and the flat outputs (next theta1, theta1', step time: float64; fall: int8) of a
    stride kernel call."""
    s = _settings(settings, t_max)
    _, gamma, mp = kernel_model(model, gamma, s)
    a, b = _check_points(theta1, dtheta1)
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    out = (np.empty(fa.size), np.empty(fa.size), np.empty(fa.size), np.empty(fa.size, dtype=np.int8))
    return gamma, mp, a.shape, fa, fb, s, out


def stride(theta1, dtheta1, gamma, *, t_max=None, settings=None, model=None):
    """One step of the Poincare map S = T o U on T(H).

    **Arguments**: ``theta1``, ``dtheta1``: post-impact stance angle (rad) and rate (rad per unit
    time sqrt(l/g)); arrays broadcast together, scalars accepted. ``gamma``: slope (rad, in (0, 0.1)).
    ``t_max``: time limit for the step (overrides ``settings.t_max``). ``model``: a
    ``walker.models.Model`` (None: the paper's; its slopes may include 0).

    **Returns** ``(theta1_next, dtheta1_next, step_time, fall)`` with the broadcast shape:
    the next point of T(H) (NaN where the walker fell), the duration of the step (or the time at
    which the fall was decided; 0 for decisions at t = 0), and the cause code (int8, 0 = stepped; see
    ``walker.FALL_CAUSES``). Points with ``theta1 <= 0`` are not on T(H): ``fall == FALL_INVALID``.
    Raises ``ValueError`` for non-finite inputs or ``gamma`` outside (0, 0.1).
    """
    gamma, mp, shape, fa, fb, s, (o1, o2, ot, of) = _stride_inputs(
        theta1, dtheta1, gamma, settings, t_max, model
    )
    stride_many(fa, fb, gamma, mp, s.args(), o1, o2, ot, of)
    res = (o1.reshape(shape), o2.reshape(shape), ot.reshape(shape), of.reshape(shape))
    if shape == ():
        return float(res[0]), float(res[1]), float(res[2]), int(res[3])
    return res


def heelstrike(theta1, dtheta1, gamma, *, t_max=None, settings=None, model=None):
    """The flow U from T(H) to H: the pre-impact state of the first admissible heelstrike.

    **Returns** ``(state, step_time, fall)``: ``state`` has shape ``(..., 4)`` in the order
    ``(theta1-, theta1'-, theta2-, theta2'-)`` (where the walker fell: the state at which the fall
    was decided, NaN for decisions at t = 0), ``step_time`` and ``fall`` as in :func:`stride`.
    """
    gamma, mp, shape, fa, fb, s, (_, _, ot, of) = _stride_inputs(
        theta1, dtheta1, gamma, settings, t_max, model
    )
    out = np.empty((fa.size, 4))
    heelstrike_many(fa, fb, gamma, mp, s.args(), out, ot, of)
    return out.reshape(shape + (4,)), ot.reshape(shape), of.reshape(shape)


def _capture_args(capture, n_max):
    """``capture`` (None, ``(points, radius)`` or ``(points, radius, periodic)``) as the kernels'
    :class:`walker.capture.CaptureIndex`."""
    if capture is None or capture is NO_CAPTURE:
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
_NO_KEY = np.uint64(0)


def count_driver(
    theta1, dtheta1, gamma, n_max, t_max, settings, parallel, capture, kernel, model, sigma, key, idx_of
):
    """The one step-counting driver of :func:`count_steps` and ``walker.noise.noisy_count_steps``
    (``sigma == 0``: the deterministic map; ``idx_of(shape)`` gives the flat stream indices of the
    starts under noise)."""
    s = _settings(settings, t_max)
    _, gamma, mp = kernel_model(model, gamma, s)
    n_max = _check_n_max(n_max)
    if kernel not in _KERNELS:
        raise ValueError(f"kernel must be one of {_KERNELS}, got {kernel!r}")
    cap = _capture_args(capture, n_max)
    a, b = _check_points(theta1, dtheta1)
    shape = a.shape
    idx = _NO_INDEX if idx_of is None else idx_of(shape)
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    o_s = np.empty(fa.size, dtype=np.int16)
    o_th, o_dth = np.empty(fa.size), np.empty(fa.size)
    o_f = np.empty(fa.size, dtype=np.int8)
    out = (o_s, o_th, o_dth, o_f)
    args = (fa, fb, idx, gamma, sigma, key, n_max, mp, s.args(), cap, *out)
    if kernel == "lanes":
        if parallel:
            import numba

            count_lanes_parallel(*args, parallel_blocks(fa.size, numba.get_num_threads()))
        else:
            count_lanes(fa, fb, idx, 0, 1, *args[3:])
    elif parallel:
        import numba

        count_parallel(*args, max(1, min(fa.size, 64 * numba.get_num_threads())))
    else:
        count_serial(*args)
    res = (o_s.reshape(shape), o_th.reshape(shape), o_dth.reshape(shape), o_f.reshape(shape))
    if shape == ():
        return int(res[0]), float(res[1]), float(res[2]), int(res[3])
    return res


def count_steps(
    theta1,
    dtheta1,
    gamma,
    n_max,
    *,
    t_max=None,
    settings=None,
    parallel=True,
    capture=None,
    kernel="lanes",
    model=None,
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
    the same results bit for bit; the choice is there for benchmarks and cross-checks. ``model``: a
    ``walker.models.Model`` (None: the paper's).
    """
    return count_driver(
        theta1, dtheta1, gamma, n_max, t_max, settings, parallel, capture, kernel, model, 0.0, _NO_KEY, None
    )


def count_steps_serial(
    theta1, dtheta1, gamma, n_max, *, t_max=None, settings=None, capture=None, kernel="lanes", model=None
):
    """:func:`count_steps` in the calling thread (GIL released): the kernel for dask tasks."""
    return count_driver(
        theta1, dtheta1, gamma, n_max, t_max, settings, False, capture, kernel, model, 0.0, _NO_KEY, None
    )


# The longest orbit one call computes (steps; 160 MB of points), and the steps one kernel call takes:
# between chunks control returns to Python, so that Ctrl-C stops a long orbit within a second or so.
ORBIT_N_MAX = 10_000_000
_ORBIT_CHUNK = 4096


def orbit(theta1, dtheta1, gamma, n, *, t_max=None, settings=None, model=None):
    """Iterate S ``n`` times from one point (``0 <= n <= ORBIT_N_MAX = 10^7``).

    **Returns** ``(points, step_times, fall)``: ``points`` of shape ``(k + 1, 2)`` with
    ``(theta1, theta1')`` on T(H) for the ``k <= n`` steps taken, their durations (length ``k``),
    and the cause code of the fall that stopped it (0 if all ``n`` steps were taken).
    """
    s = _settings(settings, t_max)
    _, gamma, mp = kernel_model(model, gamma, s)
    th, dth = _check_points(theta1, dtheta1)
    if th.shape != ():
        raise ValueError("orbit takes a single starting point")
    n = _checks.integer("n", n, 0, ORBIT_N_MAX)
    out = np.full((n + 1, 2), np.nan)
    out_t = np.full(n, np.nan)
    done, f = 0, FALL_NONE
    out[0] = float(th), float(dth)
    while done < n:
        m = min(_ORBIT_CHUNK, n - done)
        # the kernel writes its start again (the same values) at row 0 of its slice
        k, f = orbit_kernel(
            out[done, 0], out[done, 1], gamma, m, mp, s.args(), out[done : done + m + 1], out_t[done:]
        )
        done += k
        if f != FALL_NONE:
            break
    return out[: done + 1], out_t[:done], int(f)
