"""Checks and geometry shared by the grid metrics: uniform axes, frames, cell areas."""

from __future__ import annotations

import numpy as np

from .. import _checks
from ..frames import FRAMES, from_frame

__all__ = ["FRAMES"]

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


def _check_grid(mask, x, y, name="mask"):
    """``mask`` as a boolean array of shape ``(len(y), len(x))`` (a float mask would count NaN in)."""
    mask = _checks.mask(name, mask)
    if mask.ndim != 2 or mask.shape != (np.size(y), np.size(x)):
        raise ValueError(f"{name} shape {mask.shape} must be (len(y), len(x)) = ({np.size(y)}, {np.size(x)})")
    return mask


def _section_coords(x, y, frame):
    """2-D (theta1, theta1') of the cell centres, shape (len(y), len(x))."""
    X, Y = np.meshgrid(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    return from_frame(X, Y, frame)


def _cell_area(x, y, frame):
    """Area of one grid cell in section units (rad^2)."""
    return _spacing(x, "x") * _spacing(y, "y") * _JACOBIAN[frame]
