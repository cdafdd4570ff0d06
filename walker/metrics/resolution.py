"""The grid-resolution error of a share of a grid: half the share of its points on the boundary.

A grid point whose 4-neighbour carries another label could go either way at the grid's resolution;
half of those is the error a share of the grid's points (B's share of a window, an outcome's share,
the share of a disc in B) is quoted with.
"""

from __future__ import annotations

import numpy as np

from .. import _checks

__all__ = ["boundary_mask", "share_error"]


def boundary_mask(mask) -> np.ndarray:
    """The points of the 2-D boolean ``mask`` that differ from one of their 4-neighbours (both sides
    of the boundary): a boolean array of its shape."""
    m = _checks.mask("mask", mask)
    if m.ndim != 2:
        raise ValueError(f"mask must be 2-D, got shape {m.shape}")
    edge = np.zeros_like(m)
    dy = m[1:] != m[:-1]
    dx = m[:, 1:] != m[:, :-1]
    edge[1:] |= dy
    edge[:-1] |= dy
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    return edge


def share_error(mask, within=None) -> float:
    """Half the share, among the points of ``within`` (a boolean mask of the same shape; None: every
    point), of the points of ``mask`` on its boundary (:func:`boundary_mask`): the resolution error
    of ``mask``'s share of ``within``. 0 for an empty ``within``."""
    m = _checks.mask("mask", mask)
    w = np.ones_like(m) if within is None else _checks.mask("within", within)
    if w.shape != m.shape:
        raise ValueError(f"within must have the shape of mask {m.shape}, got {w.shape}")
    n = int(np.count_nonzero(w))
    return 0.5 * float(np.count_nonzero(boundary_mask(m) & m & w)) / n if n else 0.0
