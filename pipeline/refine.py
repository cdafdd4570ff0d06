"""Boundary refinement of one grid tile: a coarse sub-lattice, then only the cells where it disagrees.

Pure (no IO): the caller passes the kernel ``compute(rows, cols) -> (steps, theta1_end, dtheta1_end,
fall)`` over integer grid indices (any shape; indices outside the grid are points of the same
lattice beyond the window) and ``start(rows, cols) -> (theta1, dtheta1)``, the grid points.

**Algorithm** (:func:`refine_tile`), for a tile covering fine rows ``[j0, j1)`` and columns
``[i0, i1)`` and ``refine = R``, ``margin = M``:

1. *Coarse samples*: the kernel runs on every fine point whose row and column are multiples of ``R``
   (a global lattice, so neighbouring tiles see the same samples), covering the tile plus a halo of
   ``M + 1`` coarse samples on every side. Tiles stay independent (halo samples are recomputed by
   each tile that needs them, never read from a neighbour).
2. *Coarse cell* ``(c, d)`` = the fine points ``R c <= j < R (c + 1)``, ``R d <= i < R (d + 1)``;
   its corners are the samples ``(c, d) .. (c + 1, d + 1)``. The cell is **uniform** when all
   ``(2 M + 2)^2`` samples of the block ``c - M .. c + 1 + M`` x ``d - M .. d + 1 + M`` carry the
   same ``steps`` *and* ``fall`` code.
3. Every fine point of a uniform cell gets that label without running the kernel (``computed =
   False``); every other point is computed. Samples inside the tile are stored as computed.

**End states** of filled points: ``steps == 0`` -> the start point itself (exact: the kernel returns
the start point for an orbit that takes no step); ``steps == n_max`` -> the end state of the cell's
lower-left corner sample, *if* the end states of all samples of the block agree to ``end_tol``
(1e-12: they all reached the same point of the stable orbit, e.g. by early capture), else NaN (a
chaotic attractor, or a periodic one reached at different phases: the label is as safe as any
other filled label, the end state is not provable without the orbit, and filling lets refinement
skip the interior of B, n_max strides a point, where there is no early capture); ``0 < steps <
n_max`` -> NaN (the start of the failing step is not known without the orbit). ``computed`` says
which end states are real.

**Safety rule and when it fails.** A fine point is filled only if no sample within ``M`` coarse
cells (``M R`` fine points) of its cell differs from its corners. A region of another label is
therefore detected wherever it contains a sample near the cell; it can be missed only where it
contains *no* sample of the block: islands narrower than ``R`` points in both directions, and slits
or stripes narrower than ``R`` points that run between two sample rows (or columns) for more than
``2 (M + 1) R`` points, i.e. features nearly aligned with the lattice and thinner than its spacing
on both sides of the cell. A straight stripe wider than ``R sqrt(2)`` points always contains samples
and is never missed. Larger ``M`` catches features that come near a sample only further along their
length; large enough ``M`` (a block covering the whole tile and halo) computes every point of any
tile that is not entirely of one label.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

__all__ = ["TileResult", "coarse_span", "uniform_blocks", "refine_tile"]

END_TOL = 1e-12


class TileResult(NamedTuple):
    """One tile: ``steps``, ``fall``, ``theta1_end``, ``dtheta1_end`` and ``computed`` (bool: the kernel
    ran for that point), arrays of the tile's shape; ``n_kernel``: points the kernel ran on, halo
    samples included."""

    steps: np.ndarray
    fall: np.ndarray
    theta1_end: np.ndarray
    dtheta1_end: np.ndarray
    computed: np.ndarray
    n_kernel: int


def coarse_span(start: int, stop: int, refine: int, margin: int) -> tuple[int, int]:
    """Coarse indices ``(c0, c1)`` (inclusive) of the samples that the fine points ``[start, stop)``
    need: their cells' corners plus ``margin`` samples on each side."""
    return start // refine - margin, (stop - 1) // refine + 1 + margin


def _window_range(a: np.ndarray, w: int) -> np.ndarray:
    from numpy.lib.stride_tricks import sliding_window_view

    win = sliding_window_view(a, (w, w))
    return win.max(axis=(-2, -1)) - win.min(axis=(-2, -1))


def uniform_blocks(labels: np.ndarray, margin: int) -> np.ndarray:
    """For coarse ``labels`` (2-D integers), True for each cell whose ``(2 margin + 2)^2`` block of
    samples (the cell's corners and ``margin`` samples beyond them) is of one label; element ``[a, b]``
    is the cell whose block starts at sample ``[a, b]``."""
    return _window_range(np.asarray(labels, dtype=np.int64), 2 * margin + 2) == 0


def refine_tile(
    compute: Callable,
    start: Callable,
    rows: tuple[int, int],
    cols: tuple[int, int],
    refine: int,
    margin: int,
    n_max: int,
    *,
    end_tol: float = END_TOL,
) -> TileResult:
    """Labels of the fine points ``rows = (j0, j1)`` x ``cols = (i0, i1)`` by boundary refinement
    (module docstring: algorithm, end states, safety rule). ``compute`` and ``start`` as in the module
    docstring; ``refine >= 1``, ``margin >= 0``; ``n_max``: the step cap (``steps == n_max`` is B)."""
    R, M = int(refine), int(margin)
    if R < 1 or M < 0:
        raise ValueError("refine must be >= 1 and margin >= 0")
    (j0, j1), (i0, i1) = rows, cols
    cj0, cj1 = coarse_span(j0, j1, R, M)
    ci0, ci1 = coarse_span(i0, i1, R, M)
    CJ, CI = np.meshgrid(np.arange(cj0, cj1 + 1) * R, np.arange(ci0, ci1 + 1) * R, indexing="ij")
    cs, cth, cdth, cf = (np.asarray(a) for a in compute(CJ, CI))
    lab = cs.astype(np.int64) * 256 + (cf.astype(np.int64) & 255)
    w = 2 * M + 2
    uni = uniform_blocks(lab, M)
    with np.errstate(invalid="ignore"):
        agree = (_window_range(np.nan_to_num(cth, nan=np.inf), w) <= end_tol) & (
            _window_range(np.nan_to_num(cdth, nan=np.inf), w) <= end_tol
        )
    J, I = np.meshgrid(np.arange(j0, j1), np.arange(i0, i1), indexing="ij")
    kj, ki = J // R - j0 // R, I // R - i0 // R  # block index of the point's cell
    lj, li = J // R - cj0, I // R - ci0  # the cell's lower-left corner sample
    steps = cs[lj, li].astype(cs.dtype)
    fall = cf[lj, li].astype(cf.dtype)
    th_end = np.full(J.shape, np.nan)
    dth_end = np.full(J.shape, np.nan)
    on_sample = (J % R == 0) & (I % R == 0)
    filled = uni[kj, ki] & ~on_sample
    th_end[on_sample], dth_end[on_sample] = cth[lj, li][on_sample], cdth[lj, li][on_sample]
    zero = filled & (steps == 0)
    if zero.any():
        t0, d0 = start(J[zero], I[zero])
        th_end[zero], dth_end[zero] = t0, d0
    walk_ok = filled & (steps == n_max) & agree[kj, ki]
    th_end[walk_ok], dth_end[walk_ok] = cth[lj, li][walk_ok], cdth[lj, li][walk_ok]
    todo = ~on_sample & ~filled
    if todo.any():
        s, a, b, f = compute(J[todo], I[todo])
        steps[todo], th_end[todo], dth_end[todo], fall[todo] = s, a, b, f
    computed = on_sample | todo
    return TileResult(steps, fall, th_end, dth_end, computed, int(cs.size + np.count_nonzero(todo)))
