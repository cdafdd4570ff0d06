"""The smallest fatal perturbation of a point along directions: a radial scan, then bisection.

Generic: ``fatal(points) -> bool array`` on ``(m, 2)`` arrays says which perturbed points fail
(for the walker: fall within ``n_max`` steps). Along each of ``n_directions`` evenly spaced unit
vectors ``e(phi)`` the radius ``r`` grows by ``scan_step`` until ``point + r e`` is fatal, then
bisection brackets the first fatal radius to ``resolution``; the directions around the smallest
radius are then refined (a finer fan, twice) so that a minimum between two directions of the coarse
fan is found to the same resolution. A fatal set thinner than ``scan_step`` along a ray can be
stepped over: the scan step must resolve the fatal set's structure near the minimum, and the tests
check that halving it changes the answer by less than ``resolution``.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _checks

__all__ = ["RADIAL_DEFAULTS", "first_fatal_radius", "minimal_fatal_radius"]

RADIAL_DEFAULTS = {"n_directions": 64, "refine_fans": 2, "fan": 9}


def first_fatal_radius(fatal, point, phis, r_max, scan_step, resolution):
    """Per direction ``phis`` (rad, angles in the plane of ``point``), the smallest fatal radius
    (``inf`` where none up to ``r_max``) to ``resolution``: the scan in steps of ``scan_step``, then
    bisection. Returns ``(m,)`` floats."""
    point = np.asarray(point, dtype=float)
    e = np.stack([np.cos(phis), np.sin(phis)], axis=-1)
    lo = np.zeros(phis.size)
    hi = np.full(phis.size, math.inf)
    open_ = np.ones(phis.size, dtype=bool)
    r = 0.0
    while np.any(open_) and r < r_max:
        r = min(r + scan_step, r_max)
        idx = np.nonzero(open_)[0]
        bad = np.asarray(fatal(point + r * e[idx]), dtype=bool)
        hi[idx[bad]] = r
        lo[idx[~bad]] = r
        open_[idx[bad]] = False
    idx = np.nonzero(np.isfinite(hi))[0]
    while idx.size:
        wide = idx[hi[idx] - lo[idx] > resolution]
        if wide.size == 0:
            break
        mid = 0.5 * (lo[wide] + hi[wide])
        bad = np.asarray(fatal(point + mid[:, None] * e[wide]), dtype=bool)
        hi[wide[bad]] = mid[bad]
        lo[wide[~bad]] = mid[~bad]
        idx = wide
    return hi


def minimal_fatal_radius(
    fatal, point, *, r_max, resolution, scan_step=None, n_directions=64, refine_fans=2, fan=9
):
    """``(radius, direction, radii, phis)``: the smallest fatal perturbation of ``point`` (module
    docstring), its unit direction, and the radii of the coarse fan at its angles ``phis``. ``radius``
    is ``inf`` (direction NaN) when no direction is fatal up to ``r_max``."""
    r_max = _checks.positive("r_max", r_max)
    resolution = _checks.positive("resolution", resolution, r_max)
    scan_step = 8.0 * resolution if scan_step is None else _checks.positive("scan_step", scan_step, r_max)
    n_directions = _checks.integer("n_directions", n_directions, 4)
    phis = 2.0 * math.pi * np.arange(n_directions) / n_directions
    radii = first_fatal_radius(fatal, point, phis, r_max, scan_step, resolution)
    k = int(np.argmin(radii))
    best_r, best_phi = float(radii[k]), float(phis[k])
    if not math.isfinite(best_r):
        return math.inf, np.array([math.nan, math.nan]), radii, phis
    width = 2.0 * math.pi / n_directions
    for _ in range(refine_fans):
        fine = best_phi + np.linspace(-width, width, fan)
        rr = first_fatal_radius(fatal, point, fine, r_max, scan_step, resolution)
        j = int(np.argmin(rr))
        if rr[j] < best_r:
            best_r, best_phi = float(rr[j]), float(fine[j])
        width /= (fan - 1) / 2
    return best_r, np.array([math.cos(best_phi), math.sin(best_phi)]), radii, phis
