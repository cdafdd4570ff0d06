"""What one tile of a steps grid will cost, estimated from a sparse sample of its points: the cost
model of walker's kernels (:func:`walker.count_steps_serial`) and of boundary refinement
(:func:`walker.refine_tile`), which a scheduler uses to start the costly tiles first.

Pure (no IO): the caller passes ``points(rows, cols) -> (theta1, theta1')`` over integer grid
indices and the ``kernel(theta1, theta1') -> (steps, theta1_end, dtheta1_end, fall)`` it will run.

- **Full grids**: the kernel's seconds on every :data:`COST_SAMPLE`-th row and column (1/256 of the
  points): a tile with much of B and long transients costs most, and only running the kernel says
  how much.
- **Refined grids**: how many pairs of neighbouring samples (every :data:`COST_SAMPLE_REFINED`-th
  row and column, 1/1024: a refined tile costs about a fifth of a full one) differ in label
  (:func:`walker.refine.labels`): the boundary the refinement has to follow, which is what a refined
  tile costs (docs/refinement.md). A count, so the same on every run.

Either way about 0.4 % of the tile's work.
"""

from __future__ import annotations

import time

import numpy as np

from .refine import labels

__all__ = ["COST_SAMPLE", "COST_SAMPLE_REFINED", "tile_cost"]

COST_SAMPLE = 16
COST_SAMPLE_REFINED = 32


def _sampled(start: int, stop: int, k: int) -> np.ndarray:
    """Every ``k``-th index of ``[start, stop)``, from the middle of the first ``k`` (or the last
    index of a shorter range)."""
    return np.arange(start + min(k // 2, stop - start - 1), stop, k)


def tile_cost(kernel, points, rows: tuple[int, int], cols: tuple[int, int], refine: int) -> float:
    """Estimated cost of the tile of grid rows ``[rows[0], rows[1])`` and columns ``[cols[0],
    cols[1])`` (module docstring): the kernel's seconds on the sample when ``refine <= 1``, else the
    number of neighbouring sample pairs (along rows and along columns) whose labels differ."""
    refined = refine > 1
    k = COST_SAMPLE_REFINED if refined else COST_SAMPLE
    th, dth = points(*np.meshgrid(_sampled(*rows, k), _sampled(*cols, k), indexing="ij"))
    if not refined:
        t0 = time.perf_counter()
        kernel(th, dth)
        return time.perf_counter() - t0
    steps, _, _, fall = kernel(th, dth)
    lab = labels(steps, fall)
    return float(np.count_nonzero(lab[1:] != lab[:-1]) + np.count_nonzero(lab[:, 1:] != lab[:, :-1]))
