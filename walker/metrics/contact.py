"""The closest approach of an attractor to the complement of the basin B, measured, not gridded.

A grid puts the distance of an attractor to the complement of B at some number of cells (whatever
the true distance is below a cell); near a boundary crisis that is all a grid can say.
:func:`closest_approach` refines locally instead: starting from a grid's nearest pair (an attractor
sample, a cell outside B), it computes B's rule on small local grids that shrink onto the contact,
then brackets the boundary by bisection along the segments from the closest samples to the nearest
cells outside B. Every point is classified by the plain rule (``walker.count_steps`` with no
capture: in B when it walks ``n_max`` steps), the definition of B that the paper uses.

From a steps grid (:func:`measure_contact`): the grid's nearest cells outside B to the samples
(:func:`~walker.metrics.distance_to_complement`) give up to ``starts`` well-separated starting
points (:func:`contact_candidates`), and the smallest of their closest approaches is kept.

**In the sample count** (:func:`contact_convergence`): the attractor's samples are consecutive
iterates, and the closest approach over the first ``n`` of them can only fall as ``n`` grows -- near
the crisis the attractor visits the contact region rarely, so the distance depends on how long it
was sampled. It is measured over the first ``n_k = N / 2^k`` samples (``k = K..0``, ``n_K >=
min_count``): the curve, the count from which it stays within ``tol`` of the all-sample value, and
whether the last doubling changed it by more (then it has not converged and more samples may bring
it lower; an Aitken extrapolation of the last three is reported beside it where they fall
geometrically). Every pair measured, for whichever prefix, is a valid upper bound for every set that
holds its sample, so each count takes the nearest pair among those: the curve never rises, only
prefixes without a measured sample cost a new measurement, and the curve's last value can lie below
the all-sample measurement's, where a prefix's local grids found a nearer pair than the
all-sample ones did (gamma 0.01903 on the smoke grid: 4.8e-6 from 312 samples on, against 7.2e-6).

Coordinates: section ``(theta1, theta1')`` (rad, rad per sqrt(l/g)); distances Euclidean there.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .distance import NearestComplement, distance_to_complement

__all__ = [
    "MIN_COUNT",
    "Contact",
    "ContactConvergence",
    "closest_approach",
    "contact_candidates",
    "measure_contact",
    "contact_convergence",
]


MIN_COUNT = 64  # the fewest samples of the convergence curve: below, a chaotic attractor is barely sampled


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


def _in_basin(gamma, n_max, settings, model=None):
    from ..stride import count_steps

    def in_b(th, dth):
        th, dth = np.asarray(th, float), np.asarray(dth, float)
        return count_steps(th, dth, gamma, n_max, settings=settings, model=model)[0] >= n_max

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
    model=None,
) -> Contact:
    """The closest approach of the attractor ``samples`` ((n, 2), section coordinates) to the
    complement of B at slope ``gamma`` (rad), B the points that walk ``n_max`` steps.

    ``outside``: ``(theta1, theta1')`` of a point outside B near the closest approach (e.g. the
    nearest cell outside B of a steps grid, :func:`~walker.metrics.distance_to_complement`). Then up
    to ``levels`` local grids of ``cells`` x ``cells`` points, each a square around the closest
    sample that holds the ball through its nearest outside point, each finer than the last, are
    classified; the ``rays`` nearest (sample, outside cell) pairs of the last one are bisected until
    the bracket is below ``rel_tol`` times the distance. ``model``: a :class:`walker.models.Model`
    (None: the paper's model), whose step counts decide B. **Returns** :class:`Contact`.
    """
    z = np.asarray(samples, dtype=float).reshape(-1, 2)
    z = z[np.all(np.isfinite(z), axis=1)]
    q = np.asarray(outside, dtype=float).reshape(2)
    if z.shape[0] == 0 or not np.all(np.isfinite(q)):
        raise ValueError("closest_approach needs finite samples and a finite outside point")
    from ..stride import _check_gamma

    _check_gamma(gamma, model)
    in_b = _in_basin(gamma, n_max, settings, model)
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


def contact_candidates(near: NearestComplement, n: int) -> list[tuple[float, float]]:
    """Up to ``n`` cells outside B to refine from, ``(theta1, theta1')`` each: the nearest one to the
    samples (``near``: :func:`~walker.metrics.distance_to_complement` of the samples), then the next
    nearest that lie at least twice the grid's distance from those chosen (another part of the
    boundary, where the grid may have missed a closer approach)."""
    order = np.argsort(near.distance)
    sep = 2.0 * float(near.distance[order[0]])
    out: list[tuple[float, float]] = []
    for k in order:
        q = (float(near.theta1[k]), float(near.dtheta1[k]))
        if all(np.hypot(q[0] - a, q[1] - b) >= sep for a, b in out):
            out.append(q)
            if len(out) == n:
                break
    return out


def measure_contact(
    samples,
    in_basin,
    theta1,
    dtheta1,
    gamma: float,
    n_max: int,
    *,
    starts: int = 3,
    cells: int = 48,
    levels: int = 4,
    rays: int = 16,
    rel_tol: float = 1e-3,
    settings=None,
    model=None,
) -> tuple[NearestComplement, Contact]:
    """The closest approach of ``samples`` ((n, 2), section coordinates; non-finite rows dropped) to
    the complement of B at ``gamma`` (rad), from a steps grid: ``in_basin`` (its B, walking
    ``n_max`` steps) with its cells' section coordinates ``theta1``, ``dtheta1`` (as
    :func:`~walker.metrics.distance_to_complement` takes them). :func:`closest_approach` (its
    ``cells``, ``levels``, ``rays``, ``rel_tol``, ``settings``, ``model``: a
    :class:`walker.models.Model`, None: the paper's model) from each of ``starts``
    :func:`contact_candidates`. **Returns** ``(near, contact)``: the grid's nearest cells outside B
    to each finite sample, and the :class:`Contact` of smallest distance."""
    z = np.asarray(samples, dtype=float).reshape(-1, 2)
    z = z[np.all(np.isfinite(z), axis=1)]
    near = distance_to_complement(z[:, 0], z[:, 1], in_basin, theta1, dtheta1)
    found = [
        closest_approach(
            z,
            start,
            gamma,
            n_max,
            cells=cells,
            levels=levels,
            rays=rays,
            rel_tol=rel_tol,
            settings=settings,
            model=model,
        )
        for start in contact_candidates(near, starts)
    ]
    return near, min(found, key=lambda c: c.distance)


class ContactConvergence(NamedTuple):
    """The closest approach against the number of samples (:func:`contact_convergence`; rad).

    ``counts`` ``(K,)``: the sample counts, increasing, the last all of them; ``distance``
    ``(K,)``: the nearest measured pair whose sample is among the first ``counts[k]`` (an upper
    bound on their closest approach; module docstring); ``lower`` ``(K,)``: the lower end of the
    error bar of the measurement that found it (:class:`Contact`, for the samples it was given);
    ``measured`` ``(K,)``: whether that count took a new measurement; ``settled``: the smallest
    count from which every distance lies within ``tol`` of the last; ``settled_distance``: the distance there;
    ``converged``: ``settled < counts[-1]`` (the last doubling changed it by at most ``tol``);
    ``extrapolated``: the Aitken value of the last three distances where their decrements fall
    geometrically (NaN otherwise; at least 0); ``tol``: relative."""

    counts: np.ndarray
    distance: np.ndarray
    lower: np.ndarray
    measured: np.ndarray
    settled: int
    settled_distance: float
    converged: bool
    extrapolated: float
    tol: float


def _sample_index(z, point) -> int:
    hit = np.flatnonzero((z[:, 0] == point[0]) & (z[:, 1] == point[1]))
    return int(hit[0]) if hit.size else z.shape[0]


def contact_convergence(
    samples,
    in_basin,
    theta1,
    dtheta1,
    gamma: float,
    n_max: int,
    *,
    min_count: int = MIN_COUNT,
    tol: float = 0.01,
    full: Contact | None = None,
    **measure,
) -> ContactConvergence:
    """:func:`measure_contact` over the first ``N / 2^k`` of the ``N`` finite ``samples`` (in their
    order: consecutive iterates of the attractor), down to ``min_count`` (module docstring).

    ``samples``, ``in_basin``, ``theta1``, ``dtheta1``, ``gamma``, ``n_max`` and further keywords:
    :func:`measure_contact`'s (``model=`` among them); ``full``: its :class:`Contact` over all
    samples, when already measured; ``tol``: relative change below which the distance counts as
    settled. **Returns** :class:`ContactConvergence`. ``ValueError`` for ``min_count < 1`` or
    ``tol`` not in (0, 1).
    """
    from .. import _checks

    min_count = _checks.integer("min_count", min_count, 1)
    tol = _checks.real("tol", tol)
    if not 0.0 < tol < 1.0:
        raise ValueError(f"tol must be a number in (0, 1), got {tol!r}")
    z = np.asarray(samples, dtype=float).reshape(-1, 2)
    z = z[np.all(np.isfinite(z), axis=1)]
    n_all = z.shape[0]
    counts = [n_all]
    while counts[-1] // 2 >= min_count:
        counts.append(counts[-1] // 2)
    counts = counts[::-1]
    if full is None:
        full = measure_contact(z, in_basin, theta1, dtheta1, gamma, n_max, **measure)[1]
    known = [(_sample_index(z, full.sample), full)]  # measured pairs: (sample index, Contact)
    fresh = []
    for n in counts[::-1]:
        new = not any(i < n for i, _ in known)
        if new:
            c = measure_contact(z[:n], in_basin, theta1, dtheta1, gamma, n_max, **measure)[1]
            known.append((_sample_index(z, c.sample), c))
        fresh.append(new or n == n_all)
    # every pair measured bounds every set that holds its sample, whichever set it was found for
    best = [min((c for i, c in known if i < n), key=lambda c: c.distance) for n in counts]
    dist = np.array([c.distance for c in best])
    low = np.array([c.lower for c in best])
    fresh = np.array(fresh[::-1])
    off = np.abs(dist - dist[-1]) > tol * dist[-1]
    k = int(np.flatnonzero(off)[-1]) + 1 if off.any() else 0
    extra = math.nan
    if dist.size >= 3:
        d0, d1 = dist[-3] - dist[-2], dist[-2] - dist[-1]
        if 0 < d1 < d0:
            rho = d1 / d0
            extra = max(0.0, float(dist[-1] - d1 * rho / (1.0 - rho)))
    return ContactConvergence(
        np.array(counts, dtype=np.int64),
        dist,
        low,
        fresh,
        int(counts[k]),
        float(dist[k]),
        bool(k < len(counts) - 1),
        extra,
        tol,
    )
