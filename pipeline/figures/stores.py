"""Reading the stores the figures draw: a grid store's frame, cell centres, extent and arrays
oriented for ``imshow``, and scalars or lists kept as 0-d variables or attributes."""

from __future__ import annotations

import json

import numpy as np


def frame_of(ds) -> str:
    """The frame of a grid store (attrs ``frame``: "rotated", "section" or "heelstrike")."""
    return str(ds.attrs.get("frame", "rotated"))


def axis_values(ds):
    """1-D ``x``, ``y`` coordinates (cell centres) as float arrays."""
    x = np.asarray(ds["x"].values, dtype=float)
    y = np.asarray(ds["y"].values, dtype=float)
    return x, y


def _half(c):
    return 0.5 * abs(c[1] - c[0]) if c.size > 1 else 0.5e-3


def grid_extent(ds) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)``: outer edges of the grid cells (coords are cell centres)."""
    x, y = axis_values(ds)
    hx, hy = _half(x), _half(y)
    return (float(x.min() - hx), float(x.max() + hx), float(y.min() - hy), float(y.max() + hy))


def grid_window(ds) -> tuple[tuple[float, float], tuple[float, float]]:
    """``((x0, x1), (y0, y1))``: the window a grid store covers (outer edges of its cells)."""
    x0, x1, y0, y1 = grid_extent(ds)
    return (x0, x1), (y0, y1)


def grid_array(ds, name: str) -> np.ndarray:
    """Variable ``name`` as a ``(y, x)`` numpy array oriented with x and y increasing."""
    a = np.asarray(ds[name].transpose("y", "x").values)
    x, y = axis_values(ds)
    if x.size > 1 and x[0] > x[-1]:
        a = a[:, ::-1]
    if y.size > 1 and y[0] > y[-1]:
        a = a[::-1, :]
    return a


def n_max_of(ds) -> int:
    """Step cap of a steps store (attrs ``n_max``, else the largest stored count)."""
    if "n_max" in ds.attrs:
        return int(ds.attrs["n_max"])
    return int(np.asarray(ds["steps"].values).max())


def scalar(ds, name: str, default=np.nan) -> float:
    """A scalar stored either as a 0-d data variable or as an attribute (``default`` when absent)."""
    if name in ds.variables and ds[name].ndim == 0:
        return float(ds[name].values)
    if name in ds.attrs and ds.attrs[name] is not None:
        return float(ds.attrs[name])
    return default


def attr_list(ds, name: str) -> list:
    """A list attribute as floats, also accepted as a JSON string or a scalar."""
    v = ds.attrs.get(name, [])
    if isinstance(v, str):
        v = json.loads(v) if v.strip() else []
    if np.isscalar(v):
        v = [v]
    return [float(t) for t in v]


def fall_codes(ds) -> dict[int, str]:
    """Fall-cause meanings from a steps store's attrs ``fall_codes`` (JSON or dict)."""
    raw = ds.attrs.get("fall_codes", "{}")
    codes = json.loads(raw) if isinstance(raw, str) else dict(raw)
    return {int(k): str(v) for k, v in codes.items()}
