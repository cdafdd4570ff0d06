"""Basin entropy and boundary basin entropy (Daza et al. 2016) of labelled walker grids."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import _checks

__all__ = ["BasinEntropy", "basin_entropy", "step_classes"]


class BasinEntropy(NamedTuple):
    """Result of :func:`basin_entropy` (Daza et al. 2016).

    ``S_b``: basin entropy (mean Gibbs entropy per box, nats); ``S_bb``: boundary basin entropy
    (mean over boxes holding more than one label; NaN if there are none); ``n_boxes``,
    ``n_boundary_boxes``: the box counts; ``fractal``: ``S_bb > ln 2``, the sufficient condition of
    Daza et al. for a fractal boundary (False does not prove smoothness; with two labels every box
    has S <= ln 2, so the test can only fire with three or more labels).
    """

    S_b: float
    S_bb: float
    n_boxes: int
    n_boundary_boxes: int
    fractal: bool


def basin_entropy(labels, box):
    """Basin entropy and boundary basin entropy (Daza et al. 2016, Sci. Rep. 6:31416).

    The grid is tiled by non-overlapping ``box x box`` pixel boxes (rows and columns left over at the
    high-index edges are dropped); in each box ``S = -sum_j p_j ln p_j`` with ``p_j`` the fraction of
    its pixels carrying label ``j``. ``labels``: 2-D integer (or bool) array; for walker grids build
    them with :func:`step_classes`. Returns :class:`BasinEntropy` (entropies in nats).
    """
    labels = _checks.labels("labels", labels)
    ny, nx = labels.shape
    if min(ny, nx) < 2:
        raise ValueError(f"labels must be at least 2 x 2 for a box of 2, got shape {labels.shape}")
    box = _checks.integer("box", box, 2, min(ny, nx))
    by, bx = ny // box, nx // box
    _, inv = np.unique(labels[: by * box, : bx * box], return_inverse=True)
    codes = inv.reshape(by * box, bx * box)
    # boxes as rows of a (n_boxes, box^2) array, then per-box label histograms
    tiles = codes.reshape(by, box, bx, box).transpose(0, 2, 1, 3).reshape(by * bx, box * box)
    n_lab = int(codes.max()) + 1
    rows = np.repeat(np.arange(tiles.shape[0]), box * box)
    counts = np.bincount(rows * n_lab + tiles.ravel(), minlength=tiles.shape[0] * n_lab)
    counts = counts.reshape(tiles.shape[0], n_lab).astype(float)
    p = counts / (box * box)
    with np.errstate(divide="ignore", invalid="ignore"):
        ent = -np.where(p > 0, p * np.log(p), 0.0).sum(axis=1)
    boundary = np.count_nonzero(counts, axis=1) > 1
    s_b = float(ent.mean())
    s_bb = float(ent[boundary].mean()) if boundary.any() else math.nan
    return BasinEntropy(s_b, s_bb, int(ent.size), int(boundary.sum()), bool(s_bb > math.log(2.0)))


def step_classes(steps, in_basin, n_classes):
    """Labels for walker grids: what happens to each initial condition.

    ``steps``: steps before falling (``docs/data.md`` ``steps``); ``in_basin``: boolean B;
    ``n_classes`` = K >= 1. Returns int16 labels: ``k`` for "falls after k steps" (k = 0..K-1),
    ``K`` for "falls after >= K steps" (lumped: deep pre-images of D are too thin to resolve
    separately), ``K + 1`` for "in B". ``K = 0`` gives the two-colour labelling 0 = falls (after
    any number of steps), 1 = in B. A point with ``steps == n_max`` that is not in B (it fails the
    basin check) falls after >= K steps for any K <= n_max.
    """
    steps, in_basin = _checks.step_counts(steps, in_basin)
    K = _checks.integer("n_classes", n_classes, 0, 32766)  # labels are int16, K + 1 included
    lab = np.minimum(steps, K).astype(np.int16)
    return np.where(in_basin, np.int16(K + 1), lab).astype(np.int16)
