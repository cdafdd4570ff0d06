"""Uniform grids of starting points on T(H): cell-centre axes and the points at grid indices.

A grid covers the window ``x_range x y_range`` of a frame (:mod:`walker.frames`) with ``shape =
(rows, cols)`` cells; its points are the cell centres, rows along ``y`` and columns along ``x``
(arrays indexed ``[row, col]``, as xarray's ``("y", "x")`` dims). Every grid of the pipeline (the
steps grids, the heelstrike grid of T^-1(D), refinement's lattice beyond a tile) takes its points
from :func:`cell_centres`, so that the same index always gives the same float, bit for bit.
"""

from __future__ import annotations

import numpy as np

from .frames import from_frame

__all__ = ["cell_centres", "axes", "points", "points_at"]


def cell_centres(lo: float, hi: float, n: int, index=None) -> np.ndarray:
    """Centres of ``n`` equal cells of ``[lo, hi]`` (float64): all of them, or those at integer
    ``index`` (any shape; indices outside ``0..n-1`` continue the lattice beyond the window)."""
    idx = np.arange(int(n)) if index is None else np.asarray(index, dtype=float)
    return lo + (idx + 0.5) * ((hi - lo) / int(n))


def axes(x_range, y_range, shape) -> tuple[np.ndarray, np.ndarray]:
    """The 1-D cell-centre axes ``(x, y)`` of a grid of ``shape = (rows, cols)`` over the window."""
    rows, cols = (int(s) for s in shape)
    return cell_centres(*x_range, cols), cell_centres(*y_range, rows)


def points(frame: str, x_range, y_range, shape, window=None) -> tuple[np.ndarray, np.ndarray]:
    """``(theta1, theta1')`` of the grid points (2-D ``(rows, cols)`` arrays, section coordinates),
    all of them or those of ``window`` (``{"y": slice, "x": slice}``)."""
    x, y = axes(x_range, y_range, shape)
    if window is not None:
        x, y = x[window["x"]], y[window["y"]]
    xx, yy = np.meshgrid(x, y)
    return from_frame(xx, yy, frame)


def points_at(frame: str, x_range, y_range, shape, rows, cols) -> tuple[np.ndarray, np.ndarray]:
    """``(theta1, theta1')`` at integer grid indices ``rows`` (along y) and ``cols`` (along x), arrays of
    one shape; bit-identical to :func:`points` inside the grid, and the same lattice beyond it."""
    n_rows, n_cols = (int(s) for s in shape)
    xx = cell_centres(*x_range, n_cols, cols)
    yy = cell_centres(*y_range, n_rows, rows)
    return from_frame(xx, yy, frame)
