"""Widths of thin sets of T(H) across W^cs, along it."""

from __future__ import annotations

import numpy as np

from ..frames import check_frame as _check_frame
from ..model import wcs
from ..models import check_model
from ._grid import _cell_area, _check_grid, _section_coords

__all__ = ["width_profile"]


def width_profile(mask, x, y, frame, gamma, n_bins, *, theta1_range=None, model=None):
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
    no cell of the set), ``offset_min``, ``offset_max``, ``count``, ``clipped``. ``model``: a
    :class:`walker.models.Model` (None: the paper's model); it only sets the range of ``gamma``
    (W^cs is the stance equation's, the same for every model).
    """
    _check_frame(frame)
    g = check_model(model).check_gamma(gamma)
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise ValueError(f"n_bins must be an integer >= 1, got {n_bins!r}")
    mask = _check_grid(mask, x, y)
    T1, D1 = _section_coords(x, y, frame)
    if theta1_range is None:
        theta1_range = (float(T1.min()), float(T1.max()))
    edges = np.linspace(theta1_range[0], theta1_range[1], int(n_bins) + 1)
    border = np.zeros(mask.shape, bool)
    border[[0, -1], :] = True
    border[:, [0, -1]] = True
    t, d, on_border = T1[mask], D1[mask], border[mask]
    w = wcs(t, g)
    slope = -np.cos(0.5 * (t - g))
    off = (d - w) / np.sqrt(1.0 + slope**2)
    idx = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, n_bins - 1)
    inside = (t >= edges[0]) & (t <= edges[-1])
    idx, off, on_border = idx[inside], off[inside], on_border[inside]
    count = np.bincount(idx, minlength=n_bins)
    clipped = np.bincount(idx, weights=on_border.astype(float), minlength=n_bins) > 0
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
        "clipped": clipped,
    }
