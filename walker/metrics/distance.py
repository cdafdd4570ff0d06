"""Distances of points of T(H) (an attractor) to the complement of a set on a grid (B)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .. import _checks

__all__ = ["NearestComplement", "distance_to_complement"]


class NearestComplement(NamedTuple):
    """Result of :func:`distance_to_complement`: per query point, the Euclidean distance (rad, in
    (theta1, theta1')) to the nearest grid point not in the mask, that point's ``theta1`` and
    ``theta1'``, and its ``row``/``col`` in the grid (inf / NaN / -1 when the complement is empty)."""

    distance: np.ndarray
    theta1: np.ndarray
    dtheta1: np.ndarray
    row: np.ndarray
    col: np.ndarray


def distance_to_complement(points_theta1, points_dtheta1, mask, theta1_grid, dtheta1_grid):
    """Distance from each point to the nearest grid point outside ``mask`` (e.g. the complement of B).

    ``points_theta1``, ``points_dtheta1``: query points (broadcast, e.g. attractor samples);
    ``mask``: boolean grid; ``theta1_grid``, ``dtheta1_grid``: the section coordinates of its cells,
    broadcastable to ``mask.shape`` (the 2-D ``theta1``/``dtheta1`` coords of a store work in either
    frame); two 1-D arrays are taken as the axes ``x = theta1`` (columns), ``y = theta1'`` (rows) of
    a section-frame grid. Distances are Euclidean in (theta1, theta1') to cell *centres*, so they resolve the
    boundary to about half a cell. Uses a k-d tree over the complement's cells.
    Returns :class:`NearestComplement` with the broadcast shape of the points (distance inf, the
    rest NaN / -1, where the mask has no cell outside it). Raises ``ValueError`` for non-finite points.
    """
    from scipy.spatial import cKDTree

    mask = _checks.mask("mask", mask)
    tg = np.asarray(theta1_grid, dtype=float)
    dg = np.asarray(dtheta1_grid, dtype=float)
    if tg.ndim == 1 and dg.ndim == 1:
        # section-frame axes: theta1 along x (columns), theta1' along y (rows)
        tg, dg = tg[None, :], dg[:, None]
    tg = np.broadcast_to(tg, mask.shape)
    dg = np.broadcast_to(dg, mask.shape)
    pt, pd = np.broadcast_arrays(
        np.asarray(points_theta1, dtype=float), np.asarray(points_dtheta1, dtype=float)
    )
    shape = pt.shape
    if not (np.all(np.isfinite(pt)) and np.all(np.isfinite(pd))):
        raise ValueError("points_theta1 and points_dtheta1 must be finite (NaN or inf given)")
    rows, cols = np.nonzero(~mask)
    if rows.size == 0:
        nan = np.full(shape, np.nan)
        neg = np.full(shape, -1, dtype=np.intp)
        return NearestComplement(np.full(shape, np.inf), nan, nan.copy(), neg, neg.copy())
    cand = np.column_stack([tg[rows, cols], dg[rows, cols]])
    query = np.column_stack([pt.ravel(), pd.ravel()])
    dist, k = cKDTree(cand).query(query)
    miss = k >= cand.shape[0]  # the squared distance overflowed (a point ~1e154 away): brute force
    if miss.any():
        dd = np.hypot(query[miss, None, 0] - cand[None, :, 0], query[miss, None, 1] - cand[None, :, 1])
        k[miss], dist[miss] = dd.argmin(axis=1), dd.min(axis=1)
    r, c = rows[k], cols[k]
    return NearestComplement(
        dist.reshape(shape),
        tg[r, c].reshape(shape),
        dg[r, c].reshape(shape),
        r.reshape(shape),
        c.reshape(shape),
    )
