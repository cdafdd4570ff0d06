"""Numbers for "thin and fractal-like": areas, uncertainty exponents, basin entropy, widths, distances.

Pure functions over gridded arrays (no IO). Grid layout follows ``docs/DATA.md``: 2-D arrays have
dims ``("y", "x")``, i.e. ``array[j, i]`` sits at the cell centre ``(x[i], y[j])`` of a uniform grid;
``frame = "section"`` means ``x = theta1``, ``y = theta1'``; ``frame = "rotated"`` means
``x = u = theta1 + theta1'``, ``y = v = theta1 - theta1'``. Areas, widths and distances are always
returned in *section* units (rad^2, rad, Euclidean in ``(theta1, theta1')``), whatever the frame.

Labels for walker grids (``docs/DATA.md`` ``steps`` stores): the two-colour picture ``in_basin``
(B against everything else) for the uncertainty exponent of the boundary of B, ``steps >= 1`` for
D (whose boundary is smooth: alpha ~ 1), and :func:`step_classes` (falls after 0..K-1 steps, after
>= K steps, in B) for the basin entropy, whose fractal test needs more than two colours to exceed
ln 2.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "FRAMES",
    "UncertaintyFit",
    "BasinEntropy",
    "NearestComplement",
    "area",
    "area_with_error",
    "uncertainty_fraction",
    "uncertainty_exponent",
    "fit_uncertainty",
    "linear_region",
    "LINEAR_REGION_TOL",
    "basin_entropy",
    "step_classes",
    "default_ks",
    "width_profile",
    "distance_to_complement",
]

FRAMES = ("section", "rotated")
#: |d(theta1, theta1') / d(u, v)| for u = theta1 + theta1', v = theta1 - theta1'.
_JACOBIAN = {"section": 1.0, "rotated": 0.5}


def _spacing(a, name):
    a = np.asarray(a, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise ValueError(f"{name} must be a 1-D array of at least two cell centres")
    d = np.diff(a)
    h = abs(float(d.mean()))
    if h == 0 or not np.allclose(np.abs(d), h, rtol=1e-6, atol=0):
        raise ValueError(f"{name} must be uniformly spaced")
    return h


def _check_frame(frame):
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")


def _check_grid(mask, x, y):
    mask = np.asarray(mask)
    if mask.shape != (np.size(y), np.size(x)):
        raise ValueError(f"mask shape {mask.shape} must be (len(y), len(x)) = ({np.size(y)}, {np.size(x)})")
    return mask


def _section_coords(x, y, frame):
    """2-D (theta1, theta1') of the cell centres, shape (len(y), len(x))."""
    X, Y = np.meshgrid(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    if frame == "section":
        return X, Y
    return 0.5 * (X + Y), 0.5 * (X - Y)


def _cell_area(x, y, frame):
    """Area of one grid cell in section units (rad^2)."""
    return _spacing(x, "x") * _spacing(y, "y") * _JACOBIAN[frame]


def area(mask, x, y, frame="section"):
    """Area of a set given by a boolean ``mask`` on a uniform grid, in section units (rad^2).

    ``mask[j, i]`` is the cell centred at ``(x[i], y[j])``. ``frame="section"``: cell area ``dx dy``;
    ``frame="rotated"``: ``du dv / 2`` (the Jacobian of ``(u, v) -> (theta1, theta1')`` is 1/2).
    Returns ``count * cell area`` (float).
    """
    _check_frame(frame)
    mask = _check_grid(mask, x, y).astype(bool)
    return float(np.count_nonzero(mask)) * _cell_area(x, y, frame)


def area_with_error(
    mask_fine, x_fine, y_fine, mask_coarse, x_coarse, y_coarse, frame="section", *, order=None
):
    """Area from the fine grid with a grid-convergence error estimate.

    Both masks cover the same window at two resolutions. By default (``order=None``) returns
    ``(A_fine, |A_fine - A_coarse|)``: pixel counts of sets with rough or fractal boundaries have no
    asymptotic convergence order, so the difference of the two resolutions is the honest (and
    conservative, if the error decreases with resolution) estimate. With ``order=p`` (e.g. 1 for a
    smooth boundary counted by cell centres, whose error is then O(h) at worst) the Richardson
    extrapolation is returned instead: ``A = A_fine + (A_fine - A_coarse)/(r^p - 1)`` with the
    refinement ratio ``r = h_coarse/h_fine`` (from the x spacings), and the error
    ``|A_fine - A_coarse|/(r^p - 1)``. Units: rad^2 (section).
    """
    a_f = area(mask_fine, x_fine, y_fine, frame)
    a_c = area(mask_coarse, x_coarse, y_coarse, frame)
    diff = a_f - a_c
    if order is None:
        return a_f, abs(diff)
    r = _spacing(x_coarse, "x_coarse") / _spacing(x_fine, "x_fine")
    if not r > 1.0:
        raise ValueError("the fine grid must be finer than the coarse one for Richardson extrapolation")
    f = r ** float(order) - 1.0
    return a_f + diff / f, abs(diff) / f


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
    labels = np.asarray(labels)
    if labels.ndim != 2:
        raise ValueError("labels must be a 2-D array")
    ks = np.asarray(ks, dtype=int).ravel()
    if ks.size == 0 or np.any(ks < 1):
        raise ValueError("ks must be positive integers")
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
    if not 0.0 < tol < 1.0:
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


def _check_dx(dx):
    if not (np.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be a positive finite grid spacing, got {dx!r}")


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
    labels = np.asarray(labels)
    ks = default_ks(labels.shape) if ks is None else np.unique(np.asarray(ks, dtype=int))
    return fit_uncertainty(ks, dx, uncertainty_fraction(labels, ks), fit_range=fit_range, tol=tol)


def fit_uncertainty(ks, dx, f, *, fit_range=None, tol=LINEAR_REGION_TOL):
    """The fit of :func:`uncertainty_exponent` on fractions already measured: ``f`` (from
    :func:`uncertainty_fraction`) at the increasing integer shifts ``ks``, grid spacing ``dx``;
    ``fit_range`` and ``tol`` as there. Returns an :class:`UncertaintyFit`; raises the same
    ``ValueError``s. (Several fits of one grid's f(eps) measure it once.)"""
    _check_dx(dx)
    ks, f = np.asarray(ks, dtype=int), np.asarray(f, dtype=float)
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
        sel &= (ks >= fit_range[0]) & (ks <= fit_range[1])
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
    labels = np.asarray(labels)
    if labels.ndim != 2:
        raise ValueError("labels must be a 2-D array")
    box = int(box)
    ny, nx = labels.shape
    if box < 2 or box > min(ny, nx):
        raise ValueError(f"box must be in [2, {min(ny, nx)}], got {box}")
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

    ``steps``: steps before falling (``docs/DATA.md`` ``steps``); ``in_basin``: boolean B;
    ``n_classes`` = K >= 1. Returns int16 labels: ``k`` for "falls after k steps" (k = 0..K-1),
    ``K`` for "falls after >= K steps" (lumped: deep pre-images of D are too thin to resolve
    separately), ``K + 1`` for "in B". ``K = 0`` gives the two-colour labelling 0 = falls (after
    any number of steps), 1 = in B. A point with ``steps == n_max`` that is not in B (it fails the
    basin check) falls after >= K steps for any K <= n_max.
    """
    steps = np.asarray(steps)
    in_basin = np.asarray(in_basin, dtype=bool)
    K = int(n_classes)
    if not 0 <= K <= 32766:  # labels are int16, K + 1 included
        raise ValueError(f"n_classes must be in [0, 32766], got {n_classes!r}")
    lab = np.minimum(steps, K).astype(np.int16)
    return np.where(in_basin, np.int16(K + 1), lab).astype(np.int16)


def width_profile(mask, x, y, frame, gamma, n_bins, *, theta1_range=None):
    """Width of a thin set across W^cs (``theta1' = -2 sin((theta1 - gamma)/2)``) along it.

    The cells of ``mask`` are binned by their ``theta1`` (the position along W^cs, which is a graph
    over theta1). For each bin: ``width = A_bin / L_bin``, the set's area in the bin (rad^2) over the
    arc length of W^cs across the bin, i.e. the mean thickness normal to W^cs (exact for a band
    parallel to W^cs, counts gaps as empty; robust to pixelization); and ``extent``: the spread of
    the signed normal offsets ``(theta1' - w(theta1)) / sqrt(1 + w'(theta1)^2)`` of its cells
    (max - min, cell centres, so 0 for a one-cell-thick set; includes gaps), both in rad (section).

    ``theta1_range``: bin edges span this interval (default: the theta1 range of the grid's cell
    centres; bins at the ends of a rotated grid are only partly covered). Returns a dict of arrays
    of length ``n_bins``: ``theta1`` (bin centres), ``width``, ``extent`` (NaN where the bin holds
    no cell of the set), ``offset_min``, ``offset_max``, ``count``.
    """
    _check_frame(frame)
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise ValueError(f"n_bins must be an integer >= 1, got {n_bins!r}")
    if not (np.isfinite(gamma) and 0.0 < gamma < 0.1):
        raise ValueError(f"gamma must be a finite slope in (0, 0.1), got {gamma!r}")
    mask = _check_grid(mask, x, y).astype(bool)
    g = float(gamma)
    T1, D1 = _section_coords(x, y, frame)
    if theta1_range is None:
        theta1_range = (float(T1.min()), float(T1.max()))
    edges = np.linspace(theta1_range[0], theta1_range[1], int(n_bins) + 1)
    t, d = T1[mask], D1[mask]
    w = -2.0 * np.sin(0.5 * (t - g))
    slope = -np.cos(0.5 * (t - g))
    off = (d - w) / np.sqrt(1.0 + slope**2)
    idx = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, n_bins - 1)
    inside = (t >= edges[0]) & (t <= edges[-1])
    idx, off = idx[inside], off[inside]
    count = np.bincount(idx, minlength=n_bins)
    omin = np.full(n_bins, np.nan)
    omax = np.full(n_bins, np.nan)
    if idx.size:
        np.fmin.at(omin, idx, off)
        np.fmax.at(omax, idx, off)
    # arc length of W^cs over each bin: integral of sqrt(1 + cos^2((theta1 - gamma)/2)) d theta1
    sub = np.linspace(edges[:-1], edges[1:], 65)
    integrand = np.sqrt(1.0 + np.cos(0.5 * (sub - g)) ** 2)
    length = (0.5 * (integrand[1:] + integrand[:-1]) * np.diff(sub, axis=0)).sum(axis=0)
    width = count * _cell_area(x, y, frame) / length
    return {
        "theta1": 0.5 * (edges[:-1] + edges[1:]),
        "width": np.where(count > 0, width, np.nan),
        "extent": omax - omin,
        "offset_min": omin,
        "offset_max": omax,
        "count": count,
    }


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

    mask = np.asarray(mask, dtype=bool)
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
