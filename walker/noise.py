"""Walking on rough terrain: step counting when every step is taken on a slope of its own.

**Model.** Step ``k = 0, 1, ...`` of an orbit is taken on a slope ``gamma_k`` (rad) drawn
independently from the normal distribution of mean ``gamma`` and standard deviation ``sigma``,
truncated to ``(0, 0.1)`` by redrawing (a draw outside is discarded and the next one taken). The
post-impact state is carried unchanged from one slope to the next: ``x_{k+1} = S(x_k; gamma_k)``,
``S(.; g)`` the stride map of :func:`walker.stride` at slope ``g``, ``x = (theta1, theta1')`` on T(H)
(rad, rad per unit time sqrt(l/g)). A fall of any cause (``walker.FALL_CAUSES``) ends the walk.
``sigma = 0`` is the deterministic map exactly: no draw is made and every step uses ``gamma``.

**Random numbers** are counter-based, so that a start's slopes depend on nothing but
``(seed, i, k)`` -- not on threads, tiles, chunking or the order the points are computed in:

- the generator is Philox4x64-10 (Salmon et al. 2011), the variant ``numpy.random.Philox`` implements
  (``numpy.random`` has no Philox4x32; the tests compare this one with numpy's raw output bit for bit);
  key ``(seed, 0)``; the draw for start ``i`` (its stream index), step ``k`` and redraw attempt ``a`` is
  the block of counter ``(i, k, a, 0)`` (the fourth word is reserved for other streams);
- from the block's first two 64-bit words ``w0, w1``: uniforms ``u1 = (floor(w0 / 2^11) + 1) 2^-53``
  in ``(0, 1]`` and ``u2 = floor(w1 / 2^11) 2^-53`` in ``[0, 1)``; the normal is Box-Muller's
  ``z = sqrt(-2 ln u1) cos(2 pi u2)`` (exact in distribution for exact uniforms; 53-bit uniforms cut
  the tails at ``|z| <= 8.57``); ``gamma_k = gamma + sigma z``, kept if in ``(0, 0.1)``, else
  attempt ``a + 1``. After ``MAX_ATTEMPTS`` rejected draws the step uses ``gamma`` (an attempt is
  accepted with probability above 0.039 for the ``sigma <= 1`` allowed: that has probability below
  e^-40000).

A start's stream index ``i`` is its flat (C-order) index in the broadcast input plus
``index_offset``, or the caller's ``start_index``: a pipeline that computes a grid tile by tile gives
each tile the grid indices of its points and gets the same result as one call on the whole grid.
The kernel is the lane engine (:mod:`walker.lanes`: each lane's slope changes every stride, which
costs nothing there) with the GIL released. Results are bit-identical between runs, thread counts
and tilings on one machine; across machines they can differ where ``log``/``cos`` of the
platform's libm round differently.
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import seed as _check_seed
from ._checks import sigma as _check_sigma
from ._jit import njit
from .capture import NO_CAPTURE
from .philox import MAX_ATTEMPTS, philox4x64, slope_draw
from .stride import _check_gamma, count_driver

__all__ = [
    "MAX_ATTEMPTS",
    "philox4x64",
    "slope_draw",
    "noisy_slopes",
    "noisy_count_steps",
    "noisy_count_steps_serial",
]


def _stream_index(shape, index_offset, start_index):
    """Flat array (uint64) of the stream index of every start of the broadcast ``shape``."""
    size = math.prod(shape)
    if start_index is not None:
        if index_offset != 0:
            raise ValueError("give either index_offset or start_index, not both")
        arr = np.asarray(start_index)
        if arr.dtype.kind not in "iu":
            raise ValueError(f"start_index must be integers, got dtype {arr.dtype}")
        try:
            arr = np.broadcast_to(arr, shape)
        except ValueError:
            raise ValueError(f"start_index of shape {arr.shape} does not broadcast to {shape}") from None
        if arr.size and int(arr.min()) < 0:
            raise ValueError("start_index must be >= 0")
        return np.ascontiguousarray(arr, dtype=np.uint64).ravel()
    if isinstance(index_offset, (bool, np.bool_)) or not isinstance(index_offset, (int, np.integer)):
        raise ValueError(f"index_offset must be an integer >= 0, got {index_offset!r}")
    if not 0 <= int(index_offset) <= 2**64 - 1 - size:
        raise ValueError(f"index_offset must be an integer in [0, 2^64 - size), got {index_offset!r}")
    return np.arange(size, dtype=np.uint64) + np.uint64(int(index_offset))


def noisy_count_steps(
    theta1,
    dtheta1,
    gamma,
    sigma,
    n_max,
    seed=0,
    settings=None,
    *,
    parallel=True,
    index_offset=0,
    start_index=None,
    t_max=None,
    kernel="lanes",
    model=None,
):
    """Steps taken from each point of T(H) before falling on rough terrain, capped at ``n_max``.

    **Model** (the module docstring has the details): step ``k`` is taken on a slope drawn from
    N(``gamma``, ``sigma``^2) truncated to (0, 0.1) by redrawing, independently per step and per
    start; the post-impact state is carried unchanged, ``x_{k+1} = S(x_k; gamma_k)``; any fall ends
    the walk. ``sigma = 0`` gives exactly ``walker.count_steps(..., capture=None)``, bit for bit.

    **Arguments**: ``theta1``, ``dtheta1``: post-impact stance angle (rad) and rate (rad per unit
    time sqrt(l/g)), broadcast together; ``gamma``: mean slope (rad, in (0, 0.1)); ``sigma``:
    standard deviation of the slope (rad, in [0, 1]); ``n_max``: cap (1..32767); ``seed``: integer in
    [0, 2^64), the Philox key; ``settings``: ``walker.IntegratorSettings``; ``parallel``: numba threads
    over points (``False`` inside dask threads: runs in the calling thread with the GIL released);
    ``index_offset``: stream index of the first point (the others follow in C order), or
    ``start_index``: integer array broadcast to the points' shape, each start's stream index (a
    tile's grid indices). No early capture: capture regions belong to the deterministic map.
    ``kernel``: ``"lanes"`` (default, :mod:`walker.lanes`) or ``"scalar"`` (one point at a time):
    the same results bit for bit, as for :func:`walker.count_steps`. ``model``: a
    ``walker.models.Model`` (None: the paper's); a push-off feedback measures the stance energy
    against the slope of the step it ends.

    **Returns** ``(steps, theta1_end, dtheta1_end, fall)`` as :func:`walker.count_steps`: steps
    taken (int16, 0..n_max), the last point of T(H) reached (where the failing step started, or the
    point after ``n_max`` steps), the fall's cause code (int8, 0 = still walking). Raises
    ``ValueError`` (one line) for invalid arguments.
    """
    sigma = _check_sigma(sigma)
    key = _check_seed(seed)
    return count_driver(
        theta1,
        dtheta1,
        gamma,
        n_max,
        t_max,
        settings,
        parallel,
        NO_CAPTURE,
        kernel,
        model,
        sigma,
        key,
        lambda shape: _stream_index(shape, index_offset, start_index),
    )


def noisy_count_steps_serial(
    theta1,
    dtheta1,
    gamma,
    sigma,
    n_max,
    seed=0,
    settings=None,
    *,
    index_offset=0,
    start_index=None,
    t_max=None,
    kernel="lanes",
    model=None,
):
    """:func:`noisy_count_steps` in the calling thread (GIL released): the kernel for dask tasks."""
    return noisy_count_steps(
        theta1,
        dtheta1,
        gamma,
        sigma,
        n_max,
        seed,
        settings,
        parallel=False,
        index_offset=index_offset,
        start_index=start_index,
        t_max=t_max,
        kernel=kernel,
        model=model,
    )


@njit(cache=True, nogil=True)
def _slopes(gamma, sigma, key, idx, out):
    for i in range(idx.size):
        for k in range(out.shape[1]):
            out[i, k] = slope_draw(gamma, sigma, key, idx[i], k)


def noisy_slopes(gamma, sigma, n_steps, seed=0, index=0):
    """The slopes (rad) the starts with stream index ``index`` (integer or integer array) walk on:
    shape ``np.shape(index) + (n_steps,)``, entry ``k`` the slope of step ``k`` (the same draws as
    :func:`noisy_count_steps`, whether or not the walker gets that far)."""
    gamma = _check_gamma(gamma)
    sigma = _check_sigma(sigma)
    key = _check_seed(seed)
    if isinstance(n_steps, (bool, np.bool_)) or not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise ValueError(f"n_steps must be an integer >= 0, got {n_steps!r}")
    idx = _stream_index(np.shape(index), 0, index)
    out = np.empty((idx.size, int(n_steps)))
    _slopes(gamma, sigma, key, idx, out)
    return out.reshape(np.shape(index) + (int(n_steps),))
