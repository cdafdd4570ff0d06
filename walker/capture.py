"""Early capture: deciding that an orbit of S walks ``n_max`` steps before it has taken them.

Two kinds, both a ball of radius ``r`` around points of an attractor of S on T(H) (Euclidean
distance in ``(theta1, theta1')``, rad and rad per sqrt(l/g)):

- **orbit** (``periodic=True``): the ``p`` points of a *stable* period-``p`` orbit. An orbit that
  enters a ball stays in the orbit's basin when the ball lies where S^p contracts
  (:func:`capture_radius`): exact for ``steps``. The end state given is the orbit point at the phase
  of step ``n_max``.
- **samples** (``periodic=False``): consecutive samples ``z_0, ..., z_{n-1}`` of one orbit on the
  attractor (``z_{k+1} = S(z_k)``), for an attractor that is not a stable periodic orbit (a chaotic
  one). An orbit within ``r`` of a sample is counted as walking: right as long as the attractor's
  ``r``-neighbourhood lies in its basin, which nothing proves (at a boundary crisis the attractor
  touches the basin's boundary), so it is a *measured* approximation -- ``benchmarks/accuracy.py``
  compares it with the plain rule. Only samples ``z_j`` with ``j <= n - n_max`` are looked up, so
  that the end state given, ``z_{j + n_max - steps}``, is a stored sample: a point of the attractor
  at the right number of steps from the one met, not the orbit's own end (after a chaotic transient
  no finite precision gives that: errors grow like exp(lyapunov x steps)).

A region may also be an ellipse ``|W_k (x - z_k)| < r_k`` per point (``regions=``, from
:func:`walker.capture_regions.orbit_regions`: a stable orbit's measured regions of contraction, far
larger than the round ball); a ball is ``W_k = I``. With ellipses, an orbit captured with fewer than
``horizon`` strides left is integrated on instead, so that the end state given stays within 1e-12
of the plain rule's.

The regions are found through a uniform grid of cells (side ``h >= 2 R``, ``R`` the largest
Euclidean reach of a region) over the points' bounding box, points sorted by cell (CSR): a query
reads the at most four cells a region can touch.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import _checks
from ._jit import njit

__all__ = ["CaptureIndex", "capture_index", "capture_radius", "captured", "NO_CAPTURE"]

_MAX_CELLS = 1 << 18  # cells per index: 2 MiB of int64 starts at most


class CaptureIndex(NamedTuple):
    """The arrays the kernels read: ``points`` (n, 2); ``geom`` = [x0, y0, h, R] (float64; ``R``:
    the largest Euclidean reach of a region); ``dims`` = [nx, ny, period, n_lookup, horizon] (int64;
    ``period = 0``: samples); ``start`` (nx ny + 1) and ``order`` (n_lookup): the looked-up points of
    cell ``c`` are ``order[start[c]:start[c+1]]``; ``bases`` (n, 2, 2) and ``r2`` (n,): point
    ``k``'s region is ``|bases[k] (x - points[k])|^2 < r2[k]``."""

    points: np.ndarray
    geom: np.ndarray
    dims: np.ndarray
    start: np.ndarray
    order: np.ndarray
    bases: np.ndarray
    r2: np.ndarray


def capture_index(points, radius, periodic=True, n_max=1, *, regions=None) -> CaptureIndex:
    """A :class:`CaptureIndex` of ``points`` ((p, 2): a stable periodic orbit when ``periodic``,
    else consecutive samples of one orbit on the attractor) with ball ``radius`` (>= 0; 0 or no
    points: nothing is ever captured), or, for an orbit, the ellipses of ``regions`` (a
    :class:`walker.capture_regions.OrbitRegions`; ``radius`` is then ignored). ``n_max``: the step
    cap the index will be used with (samples: only the first ``n - n_max + 1`` are looked up).
    Raises ``ValueError`` for non-finite points or a negative or non-finite radius."""
    pts = np.ascontiguousarray(_checks.points("capture points", points))
    r = _checks.real("capture radius", radius)
    if r < 0.0:
        raise ValueError(f"capture radius must be a finite number >= 0, got {radius!r}")
    n_max = _checks.n_max(n_max)
    n_look = pts.shape[0] if periodic else max(pts.shape[0] - int(n_max) + 1, 0)
    horizon = 0
    if regions is not None:
        if not periodic or len(regions.radii) != pts.shape[0]:
            raise ValueError("regions are a periodic orbit's, one per point")
        bases = np.ascontiguousarray(regions.bases, dtype=float)
        rad = np.asarray(regions.radii, dtype=float)
        r, horizon = float(np.max(regions.reach, initial=0.0)), int(regions.horizon)
        r2 = rad * rad
    else:
        bases = np.ascontiguousarray(np.broadcast_to(np.eye(2), (pts.shape[0], 2, 2)))
        r2 = np.full(pts.shape[0], r * r)
    if r == 0.0 or n_look == 0:
        return NO_CAPTURE
    look = pts[:n_look]
    lo, hi = look.min(axis=0) - r, look.max(axis=0) + r
    span = float(max(hi[0] - lo[0], hi[1] - lo[1]))
    # cells no smaller than the ball's diameter (a ball touches <= 4 cells) and not too many of them
    h = max(2.0 * r, span / math.sqrt(_MAX_CELLS), 1e-300)
    nx = int(math.floor((hi[0] - lo[0]) / h)) + 1
    ny = int(math.floor((hi[1] - lo[1]) / h)) + 1
    cell = np.floor((look[:, 0] - lo[0]) / h).astype(np.int64) * ny + np.floor(
        (look[:, 1] - lo[1]) / h
    ).astype(np.int64)
    order = np.argsort(cell, kind="stable").astype(np.int64)
    start = np.searchsorted(cell[order], np.arange(nx * ny + 1)).astype(np.int64)
    period = pts.shape[0] if periodic else 0
    return CaptureIndex(
        pts,
        np.array([lo[0], lo[1], h, r]),
        np.array([nx, ny, period, n_look, horizon], dtype=np.int64),
        start,
        order,
        bases,
        r2,
    )


NO_CAPTURE = CaptureIndex(
    np.zeros((0, 2)),
    np.array([0.0, 0.0, 1.0, 0.0]),
    np.array([0, 0, 0, 0, 0], dtype=np.int64),
    np.zeros(1, dtype=np.int64),
    np.zeros(0, dtype=np.int64),
    np.zeros((0, 2, 2)),
    np.zeros(0),
)


@njit(cache=True, nogil=True)
def captured(th, dth, steps, n_max, cap):
    """Index of the point of ``cap`` (a :class:`CaptureIndex`) whose end state an orbit at
    ``(th, dth)`` after ``steps`` steps is given (see the module docstring), or -1 when it is in no
    region (or, with ellipses, has fewer than ``horizon`` strides left)."""
    dims, geom, points, bases, r2 = cap.dims, cap.geom, cap.points, cap.bases, cap.r2
    n_look = dims[3]
    if n_look == 0 or n_max - steps < dims[4]:
        return -1
    x0, y0, h, r = geom[0], geom[1], geom[2], geom[3]
    nx, ny, period = dims[0], dims[1], dims[2]
    fa, fb = (th - r - x0) / h, (th + r - x0) / h
    ga, gb = (dth - r - y0) / h, (dth + r - y0) / h
    if not (fb >= 0.0 and fa <= nx and gb >= 0.0 and ga <= ny):  # also keeps the casts in range
        return -1
    ia, ib = max(int(math.floor(fa)), 0), min(int(math.floor(fb)), nx - 1)
    ja, jb = max(int(math.floor(ga)), 0), min(int(math.floor(gb)), ny - 1)
    for i in range(ia, ib + 1):
        for j in range(ja, jb + 1):
            c = i * ny + j
            for q in range(cap.start[c], cap.start[c + 1]):
                k = cap.order[q]
                d0 = th - points[k, 0]
                d1 = dth - points[k, 1]
                u0 = bases[k, 0, 0] * d0 + bases[k, 0, 1] * d1
                u1 = bases[k, 1, 0] * d0 + bases[k, 1, 1] * d1
                if u0 * u0 + u1 * u1 < r2[k]:
                    if period > 0:
                        return (k + n_max - steps) % period
                    return k + n_max - steps
    return -1


def capture_radius(jacobian, scale=1e-6):
    """Radius of the early-capture ball for a stable periodic orbit (see :func:`count_steps`).

    **Arguments**: ``jacobian``: the 2x2 Jacobian of S^p at an orbit point; ``scale``: the
    distance (in (theta1, theta1')) below which S^p is taken as linear -- its quadratic remainder is
    of order ``scale^2``, far below the contraction it must not undo.

    **Returns** ``scale * (1 - rho) / kappa`` with ``rho`` the spectral radius and ``kappa`` the
    condition number of the eigenvector matrix (the transient growth of a non-normal linear map), so
    that an orbit entering the ball stays within ``scale`` of the orbit and converges; 0 when the
    orbit is not stable (no capture).
    """
    scale = _checks.positive("scale", scale)
    J = _checks.real_array("jacobian", jacobian, "a 2x2 matrix (4 real numbers)")
    if J.size != 4:
        raise ValueError(f"jacobian must be a 2x2 matrix (4 real numbers), got shape {J.shape}")
    J = J.reshape(2, 2)
    lam, vec = np.linalg.eig(J)
    rho = float(np.max(np.abs(lam)))
    if not (np.isfinite(rho) and rho < 1.0):
        return 0.0
    kappa = float(np.linalg.cond(vec))
    if not np.isfinite(kappa):
        return 0.0
    return float(scale) * (1.0 - rho) / kappa
