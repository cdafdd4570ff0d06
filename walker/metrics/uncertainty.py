"""The uncertainty exponent of a basin boundary: f(eps), the fraction of eps-uncertain points, and
its power law f ~ eps^alpha (box-counting dimension 2 - alpha)."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .. import _checks

__all__ = [
    "UncertaintyFit",
    "LINEAR_REGION_TOL",
    "uncertainty_fraction",
    "uncertainty_exponent",
    "fit_uncertainty",
    "linear_region",
    "default_ks",
]


def _uncertain(labels, k, core):
    """Boolean array over ``core`` (slices of the points measured): label differs at +-k along x or y."""
    ny, nx = labels.shape
    (j0, j1), (i0, i1) = core
    c = labels[j0:j1, i0:i1]
    out = np.zeros(c.shape, dtype=bool)
    for dj, di in ((k, 0), (-k, 0), (0, k), (0, -k)):
        out |= labels[j0 + dj : j1 + dj, i0 + di : i1 + di] != c
    return out


def uncertainty_fraction(labels, ks):
    """Fraction f(eps) of eps-uncertain grid points, eps = k pixels.

    A point is eps-uncertain when its label differs from the label at least one of the four points
    shifted by ``+-k`` pixels along x or along y. Only points whose four shifted points are inside
    the grid for the *largest* k are measured, the same set for every k, so that f(eps) is measured
    on one region (no edge bias between different eps). ``labels``: 2-D integer (or bool) array;
    ``ks``: positive integers. Returns an array of fractions (dimensionless), one per k.
    """
    labels = _checks.labels("labels", labels)
    ks = _shifts(ks)
    kmax = int(ks.max())
    ny, nx = labels.shape
    if ny <= 2 * kmax or nx <= 2 * kmax:
        raise ValueError(f"grid {labels.shape} too small for a shift of {kmax} pixels")
    core = ((kmax, ny - kmax), (kmax, nx - kmax))
    return np.array([_uncertain(labels, int(k), core).mean() for k in ks])


class UncertaintyFit(NamedTuple):
    """Result of :func:`uncertainty_exponent`.

    ``alpha``: uncertainty exponent (slope of log f against log eps); ``stderr``: its standard error
    from the least-squares fit; ``eps``: the shifts (x units: k dx); ``f``: the uncertain fractions;
    ``fit_range``: ``(eps_min, eps_max)`` of the points used in the fit. ``dimension``: box-counting
    dimension of the boundary, ``2 - alpha``.
    """

    alpha: float
    stderr: float
    eps: np.ndarray
    f: np.ndarray
    fit_range: tuple

    @property
    def dimension(self):
        return 2.0 - self.alpha


def default_ks(shape, n=12):
    """Geometric integer shifts from 1 to about min(shape)/16 pixels (the default for
    :func:`uncertainty_exponent`): small enough that f(eps) is far from saturating and that the
    measured core keeps most of the grid."""
    kmax = max(2, min(shape) // 16)
    return np.unique(np.round(np.geomspace(1, kmax, n)).astype(int))


#: Relative tolerance of :func:`linear_region` (FractalDimensions.jl's default for the same rule).
LINEAR_REGION_TOL = 0.25


def linear_region(x, y, tol=LINEAR_REGION_TOL):
    """The largest linear region of the curve ``y(x)`` (``x`` increasing): ``(i0, i1)``, the first
    and last index of its points (inclusive).

    The sequential rule of Datseris, Kottlarz, Braun and Parlitz (Chaos 33, 102101, 2023;
    ``LargestLinearRegion`` of FractalDimensions.jl, one point per step): scanning the local slopes
    ``s_i = (y[i+1] - y[i]) / (x[i+1] - x[i])`` in order, a region goes on while each ``s_i``
    agrees with the region's first local slope ``s_a`` to the relative tolerance ``tol``
    (``|s_i - s_a| <= tol max(|s_i|, |s_a|)``); the first ``s_i`` that does not starts a new region
    at point ``i`` (neighbouring regions share that point). *Largest* means widest in ``x``; of
    equally wide ones, the first. A power law seen in log-log is one region; where it saturates (a
    thin set: f(eps) grows more slowly once eps exceeds the set's width) the local slope drifts
    away and a new region starts. Raises ``ValueError`` for fewer than two points, non-finite
    values, ``x`` not strictly increasing or ``tol`` outside (0, 1).
    """
    x = np.asarray(x, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if x.size != y.size or x.size < 2:
        raise ValueError("x and y must have the same length, at least 2")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(np.diff(x) > 0)):
        raise ValueError("x must be finite and strictly increasing, y finite")
    if not 0.0 < _checks.real("tol", tol) < 1.0:
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")
    s = np.diff(y) / np.diff(x)
    starts = [0]
    for i in range(1, s.size):
        s0 = s[starts[-1]]
        if abs(s[i] - s0) > tol * max(abs(s[i]), abs(s0)):
            starts.append(i)
    ends = starts[1:] + [x.size - 1]
    widths = [x[b] - x[a] for a, b in zip(starts, ends, strict=True)]
    k = int(np.argmax(widths))  # the first of the widest
    return starts[k], ends[k]


def _shifts(ks):
    """``ks`` as a non-empty 1-D int array of positive integer shifts (pixels)."""
    arr = np.asarray(ks)
    if arr.dtype.kind not in "iu" or arr.ndim > 1 or arr.size == 0 or np.any(arr < 1):
        raise ValueError(
            f"ks must be a non-empty 1-D array of positive integer shifts, got {_checks.describe(ks)}"
        )
    return arr.astype(int).ravel()


def _check_dx(dx):
    try:
        ok = _checks.positive("dx", dx)
    except ValueError:
        raise ValueError(f"dx must be a positive finite grid spacing, got {dx!r}") from None
    return ok


def uncertainty_exponent(labels, dx, ks=None, *, fit_range=None, tol=LINEAR_REGION_TOL):
    """Uncertainty exponent alpha of a labelled grid: f(eps) ~ eps^alpha (McDonald et al. 1985).

    ``labels``: 2-D array of basin labels; ``dx``: grid spacing (x units; shifts along y use the same
    pixel count, so for dx != dy eps is ``k dx`` in both directions' pixel units); ``ks``: integer
    shifts (default :func:`default_ks`). ``fit_range``: which shifts the fit uses, among those with
    f > 0: ``None`` (default) all of them; ``"linear"`` the largest linear region of log f against
    log eps (:func:`linear_region` with ``tol``), the scaling range of a real basin, where the
    smallest shifts may feel the pixels and the largest the saturation of a thin set; or
    ``(k_min, k_max)`` in pixels, inclusive. The fit is ordinary least squares of ``log f`` on
    ``log eps``. The box-counting dimension of the boundary is ``2 - alpha`` (phase-space
    dimension 2).

    **Returns** :class:`UncertaintyFit` ``(alpha, stderr, eps, f, fit_range)``; its ``fit_range``
    is the ``(eps_min, eps_max)`` of the points used. With fewer than 3 fit points ``stderr`` is
    NaN. Raises ``ValueError`` where ``dx`` is not a positive finite number or fewer than two shifts
    with f > 0 are left to fit.
    """
    _check_dx(dx)  # before measuring f
    labels = _checks.labels("labels", labels)
    ks = default_ks(labels.shape) if ks is None else np.unique(_shifts(ks))
    return fit_uncertainty(ks, dx, uncertainty_fraction(labels, ks), fit_range=fit_range, tol=tol)


def fit_uncertainty(ks, dx, f, *, fit_range=None, tol=LINEAR_REGION_TOL):
    """The fit of :func:`uncertainty_exponent` on fractions already measured: ``f`` (from
    :func:`uncertainty_fraction`) at the increasing integer shifts ``ks``, grid spacing ``dx``;
    ``fit_range`` and ``tol`` as there. Returns an :class:`UncertaintyFit`; raises the same
    ``ValueError``s. (Several fits of one grid's f(eps) measure it once.)"""
    _check_dx(dx)
    ks = _shifts(ks)
    if not np.all(np.diff(ks) > 0):
        raise ValueError("ks must be strictly increasing shifts")
    f = _checks.real_array("f", f, "a 1-D array of fractions in [0, 1], one per shift").ravel()
    if f.size != ks.size:
        raise ValueError(f"f must hold one fraction per shift: {ks.size} shifts, got {f.size} fractions")
    if not np.all((f >= 0) & (f <= 1)):
        raise ValueError("f must be fractions in [0, 1] (NaN refused)")
    eps = ks * float(dx)
    sel = f > 0
    if isinstance(fit_range, str):
        if fit_range != "linear":
            raise ValueError(f"fit_range must be None, 'linear' or (k_min, k_max), got {fit_range!r}")
        if np.count_nonzero(sel) >= 2:
            idx = np.flatnonzero(sel)
            a, b = linear_region(np.log(eps[idx]), np.log(f[idx]), tol)
            sel = np.zeros_like(sel)
            sel[idx[a : b + 1]] = True
    elif fit_range is not None:
        if not (isinstance(fit_range, (tuple, list)) and len(fit_range) == 2):
            raise ValueError(f"fit_range must be None, 'linear' or (k_min, k_max), got {fit_range!r}")
        lo = _checks.integer("fit_range k_min", fit_range[0], 1)
        hi = _checks.integer("fit_range k_max", fit_range[1], lo)
        sel &= (ks >= lo) & (ks <= hi)
    if np.count_nonzero(sel) < 2:
        raise ValueError("need at least two shifts with f > 0 inside the fit range")
    lx, ly = np.log(eps[sel]), np.log(f[sel])
    A = np.vstack([lx, np.ones_like(lx)]).T
    coef, res, _, _ = np.linalg.lstsq(A, ly, rcond=None)
    n = lx.size
    if n > 2:
        resid = ly - A @ coef
        s2 = float(resid @ resid) / (n - 2)
        stderr = math.sqrt(s2 / float(((lx - lx.mean()) ** 2).sum()))
    else:
        stderr = math.nan
    return UncertaintyFit(float(coef[0]), stderr, eps, f, (float(eps[sel].min()), float(eps[sel].max())))
