"""The closest approach of an attractor to the complement of the basin B, measured, not gridded.

A grid puts the distance of an attractor to the complement of B at some number of cells (whatever
the true distance is below a cell); near a boundary crisis that is all a grid can say.
:func:`closest_approach` refines locally instead: starting from a grid's nearest pair (an attractor
sample, a cell outside B), it computes B's rule on small local grids that shrink onto the contact,
then brackets the boundary by bisection along the segments from the closest samples to the nearest
cells outside B. Every point is classified by the plain rule (``walker.count_steps`` with no
capture: in B when it walks ``n_max`` steps), the definition of B that the paper uses.

Coordinates: section ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); distances Euclidean there.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .distance import distance_to_complement

__all__ = ["Contact", "closest_approach"]


class Contact(NamedTuple):
    """What :func:`closest_approach` measured (rad, section coordinates).

    ``distance``: ``|sample - outside|``, an attractor sample's distance to a point that the plain
    rule puts outside B -- an upper bound on the true closest approach, exact to ``bracket`` (the
    last bisection interval); ``lower``: no cell centre of the finest local grid outside B is closer
    to any sample than ``lower + spacing / sqrt(2)`` -- the lower end of the error bar, at that
    grid's ``spacing``; ``sample``, ``outside``, ``inside``: the attractor sample, the point outside
    B, and the last point of the bracket still in B (each ``(theta1, theta1')``); ``grid_distance``:
    the starting grid's estimate; ``levels``: local grids computed; ``evaluations``: points
    classified; ``local_x``, ``local_y``, ``local_in_basin``: the finest local grid (its theta1 and
    theta1' cell-centre axes and B on it, rows along theta1'), for a magnified view of the contact.
    ``distance == lower == 0`` where a sample itself is outside B."""

    distance: float
    lower: float
    bracket: float
    spacing: float
    sample: tuple[float, float]
    outside: tuple[float, float]
    inside: tuple[float, float]
    grid_distance: float
    levels: int
    evaluations: int
    local_x: np.ndarray
    local_y: np.ndarray
    local_in_basin: np.ndarray


def _in_basin(gamma, n_max, settings):
    from ..stride import count_steps

    def in_b(th, dth):
        return (
            count_steps(np.asarray(th, float), np.asarray(dth, float), gamma, n_max, settings=settings)[0]
            >= n_max
        )

    return in_b


def closest_approach(
    samples,
    outside,
    gamma: float,
    n_max: int,
    *,
    cells: int = 48,
    levels: int = 4,
    rays: int = 16,
    rel_tol: float = 1e-3,
    settings=None,
) -> Contact:
    """The closest approach of the attractor ``samples`` ((n, 2), section coordinates) to the
    complement of B at slope ``gamma`` (rad), B the points that walk ``n_max`` steps.

    ``outside``: ``(theta1, theta1')`` of a point outside B near the closest approach (e.g. the
    nearest cell outside B of a steps grid, :func:`~walker.metrics.distance_to_complement`). Then up
    to ``levels`` local grids of ``cells`` x ``cells`` points, each a square around the closest
    sample that holds the ball through its nearest outside point, each finer than the last, are
    classified; the ``rays`` nearest (sample, outside cell) pairs of the last one are bisected until
    the bracket is below ``rel_tol`` times the distance. **Returns** :class:`Contact`.
    """
    z = np.asarray(samples, dtype=float).reshape(-1, 2)
    z = z[np.all(np.isfinite(z), axis=1)]
    q = np.asarray(outside, dtype=float).reshape(2)
    if z.shape[0] == 0 or not np.all(np.isfinite(q)):
        raise ValueError("closest_approach needs finite samples and a finite outside point")
    in_b = _in_basin(gamma, n_max, settings)
    d_all = np.hypot(z[:, 0] - q[0], z[:, 1] - q[1])
    k = int(np.argmin(d_all))
    grid_d = float(d_all[k])
    evals = 0
    p = z[k]
    empty = (np.empty(0), np.empty(0), np.empty((0, 0), bool))
    if not bool(in_b(p[0], p[1])):
        return Contact(0.0, 0.0, 0.0, 0.0, tuple(p), tuple(p), tuple(p), grid_d, 0, 1, *empty)
    best_d, best_q = grid_d, q
    lower, spacing, done, local = 0.0, 2.0 * grid_d, 0, empty
    pairs = [(p, q)]
    for _ in range(levels):
        # a square around the closest sample holding the ball through the best outside point so far
        half = 1.05 * best_d
        axis = np.linspace(-half, half, cells)
        spacing = float(axis[1] - axis[0])
        gx, gy = np.meshgrid(p[0] + axis, p[1] + axis)
        mask = np.asarray(in_b(gx, gy))
        evals += mask.size
        done += 1
        local = (p[0] + axis, p[1] + axis, mask)
        if mask.all():  # nothing outside B at this resolution: the known outside point stays the best
            lower = max(lower, half - spacing / math.sqrt(2.0))
            break
        near = z[np.hypot(z[:, 0] - p[0], z[:, 1] - p[1]) <= 2.0 * half]
        res = distance_to_complement(near[:, 0], near[:, 1], mask, gx, gy)
        j = int(np.argmin(res.distance))
        d_grid = float(res.distance[j])
        lower = max(0.0, d_grid - spacing / math.sqrt(2.0))
        if d_grid < best_d:
            best_d, best_q, p = d_grid, np.array([res.theta1[j], res.dtheta1[j]]), near[j]
        # candidate segments for the bisection: the closest samples to their nearest outside cells
        order = np.argsort(res.distance)[:rays]
        pairs = [(near[i], np.array([res.theta1[i], res.dtheta1[i]])) for i in order] + [(p, best_q)]
        if spacing / math.sqrt(2.0) <= 0.05 * best_d:  # the error bar is a few % of the distance
            break
    best = None
    for a, b in pairs:
        length = float(np.hypot(*(b - a)))
        if best is not None and length >= best[0]:
            continue  # its crossing lies before b: it cannot beat the best one
        lo, hi = 0.0, 1.0  # in B at lo (a sample), outside at hi (a point outside B)
        while (hi - lo) * length > rel_tol * best_d:
            mid = 0.5 * (lo + hi)
            m = a + mid * (b - a)
            evals += 1
            if bool(in_b(m[0], m[1])):
                lo = mid
            else:
                hi = mid
        if best is None or hi * length < best[0]:
            best = (
                hi * length,
                tuple(a),
                tuple(a + hi * (b - a)),
                tuple(a + lo * (b - a)),
                (hi - lo) * length,
            )
    d, sample, out, inside, bracket = best
    return Contact(
        float(d),
        float(min(lower, d)),
        float(bracket),
        spacing,
        sample,
        out,
        inside,
        grid_d,
        done,
        evals,
        *local,
    )
