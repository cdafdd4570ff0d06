"""Local basin stability (Menck, Heitzig, Marwan, Kurths, "How basin stability complements the
linear-stability paradigm", Nature Physics 9, 89-92, 2013): the probability that a perturbation drawn
uniformly from the disc of radius r around the gait's point, in ``(theta1, theta1')`` of T(H),
returns to the gait -- here: the walker started there keeps walking ``n_max`` steps (it is in B), a
binomial probability with its standard error ``sqrt(p (1 - p) / N)``.

Two estimates: Monte Carlo (:func:`local_basin_stability`; uniform points in the disc, drawn by the
counter-based Philox generator keyed by ``seed`` with the radius's float64 bits as its counter, so a
radius's sample is the same whichever other radii are asked with it) and from a stored grid of B
(:func:`grid_basin_stability`: the share of the grid's points inside the disc that lie in B; its error
half the share of those on B's boundary, the grid's resolution).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..metrics.resolution import share_error

__all__ = [
    "BasinStability",
    "disc_samples",
    "basin_stability_mc",
    "local_basin_stability",
    "grid_basin_stability",
]


@dataclass(frozen=True)
class BasinStability:
    """``radii`` (rad-like, in ``(theta1, theta1')``), ``probability`` and ``error`` per radius,
    ``n`` (points per radius), ``point`` (the disc's centre), ``method`` ("monte carlo" or "grid")."""

    radii: np.ndarray
    probability: np.ndarray
    error: np.ndarray
    n: np.ndarray
    point: np.ndarray
    method: str


def disc_samples(point, radius, n, seed, index):
    """``n`` points uniform in the disc of ``radius`` around ``point`` (``(n, 2)``), from Philox
    keyed by ``seed`` at counter ``index``."""
    rng = np.random.Generator(np.random.Philox(key=int(seed), counter=[0, 0, 0, int(index)]))
    u, v = rng.random(n), rng.random(n)
    r = radius * np.sqrt(u)
    a = 2.0 * math.pi * v
    return np.asarray(point, dtype=float) + np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)


def _radii(radii):
    radii = _checks.real_array("radii", radii, "positive radii").ravel()
    if radii.size == 0 or not np.all(radii > 0) or not np.all(np.isfinite(radii)):
        raise ValueError("radii must be positive finite numbers")
    return radii


def basin_stability_mc(inside, point, radii, n_samples, seed=0):
    """Monte Carlo local basin stability of a basin given by ``inside(points) -> bool`` (``(m, 2)``
    arrays): a :class:`BasinStability`."""
    radii = _radii(radii)
    n_samples = _checks.integer("n_samples", n_samples, 1)
    point = _checks.point("point", point)
    p = np.empty(radii.size)
    for k, r in enumerate(radii):
        # the counter is the radius's own bits: a radius's sample does not depend on the others asked
        index = int(np.float64(r).view(np.uint64))
        p[k] = float(np.mean(np.asarray(inside(disc_samples(point, r, n_samples, seed, index)), dtype=bool)))
    err = np.sqrt(p * (1.0 - p) / n_samples)
    return BasinStability(radii, p, err, np.full(radii.size, n_samples), point, "monte carlo")


def local_basin_stability(
    gamma, radii, *, model=None, n_samples=1000, n_max=200, point=None, seed=0, settings=None
):
    """Local basin stability of the walker's gait at slope ``gamma`` (module docstring; ``point``:
    None, the stable period-1 gait). Returns :class:`BasinStability`."""
    from ..stride import _settings, count_steps, kernel_model
    from .fatal import gait_point

    model, gamma, _ = kernel_model(model, gamma, _settings(settings, None))
    n_max = _checks.n_max(n_max)
    z = gait_point(gamma, model, settings)[0] if point is None else _checks.point("point", point)

    def inside(pts):
        ok = pts[:, 0] > 0.0
        out = np.zeros(pts.shape[0], dtype=bool)
        if ok.any():
            out[ok] = (
                count_steps(pts[ok, 0], pts[ok, 1], gamma, n_max, settings=settings, model=model)[0] >= n_max
            )
        return out

    return basin_stability_mc(inside, z, radii, n_samples, seed)


def grid_basin_stability(in_basin, theta1, dtheta1, point, radii):
    """Local basin stability from a grid: ``in_basin`` (bool, any shape) at the points ``theta1``,
    ``dtheta1`` (section coordinates, same shape); per radius the share of the grid points within it
    of ``point`` that are in B, its error half the share of them on B's boundary (a grid neighbour
    outside B). Returns :class:`BasinStability`."""
    inb = _checks.mask("in_basin", in_basin)
    th = np.asarray(theta1, dtype=float)
    dth = np.asarray(dtheta1, dtype=float)
    if th.shape != inb.shape or dth.shape != inb.shape:
        raise ValueError("theta1 and dtheta1 must have the shape of in_basin")
    point = _checks.point("point", point)
    radii = _radii(radii)
    d = np.hypot(th - point[0], dth - point[1])
    p, err, n = np.empty(radii.size), np.empty(radii.size), np.empty(radii.size, dtype=int)
    for k, r in enumerate(radii):
        sel = d <= r
        n[k] = int(sel.sum())
        p[k] = float(inb[sel].mean()) if n[k] else math.nan
        err[k] = share_error(inb, sel) if n[k] else math.nan
    return BasinStability(radii, p, err, n, point, "grid")
