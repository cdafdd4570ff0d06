"""Areas of sets on uniform grids of T(H), in section units (rad^2), with grid-convergence errors."""

from __future__ import annotations

import numpy as np

from ..frames import check_frame as _check_frame
from ._grid import _cell_area, _check_grid, _spacing

__all__ = ["area", "area_with_error"]


def area(mask, x, y, frame="section"):
    """Area of a set given by a boolean ``mask`` on a uniform grid, in section units (rad^2).

    ``mask[j, i]`` is the cell centred at ``(x[i], y[j])``. ``frame="section"``: cell area ``dx dy``;
    ``frame="rotated"``: ``du dv / 2`` (the Jacobian of ``(u, v) -> (theta1, theta1')`` is 1/2).
    Returns ``count * cell area`` (float). Raises ``ValueError`` for a mask that is not boolean (a
    float mask would count NaN as inside) or not of shape ``(len(y), len(x))``.
    """
    return _area(mask, x, y, frame, "mask")


def _area(mask, x, y, frame, name):
    _check_frame(frame)
    return float(np.count_nonzero(_check_grid(mask, x, y, name))) * _cell_area(x, y, frame)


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
    a_f = _area(mask_fine, x_fine, y_fine, frame, "mask_fine")
    a_c = _area(mask_coarse, x_coarse, y_coarse, frame, "mask_coarse")
    diff = a_f - a_c
    if order is None:
        return a_f, abs(diff)
    r = _spacing(x_coarse, "x_coarse") / _spacing(x_fine, "x_fine")
    if not r > 1.0:
        raise ValueError("the fine grid must be finer than the coarse one for Richardson extrapolation")
    f = r ** float(order) - 1.0
    return a_f + diff / f, abs(diff) / f
