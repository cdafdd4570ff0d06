"""The xarray side of grids: coordinates with units, and lazy placeholders of template variables."""

from __future__ import annotations

import numpy as np

from ..config import grids

__all__ = ["UNITS", "var_attrs", "coords", "lazy"]

UNITS = {
    "theta1": ("rad", "stance angle theta1 on T(H)"),
    "dtheta1": ("rad / sqrt(l/g)", "stance rate theta1' on T(H)"),
    "u": ("rad", "u = theta1 + theta1'"),
    "v": ("rad", "v = theta1 - theta1'"),
}
_AXIS_NAMES = {"rotated": ("u", "v"), "section": ("theta1", "dtheta1")}


def var_attrs(name: str) -> dict:
    """``units`` and ``long_name`` of a coordinate of :data:`UNITS`."""
    units, long_name = UNITS[name]
    return {"units": units, "long_name": long_name}


def coords(grid: dict) -> dict:
    """xarray coords of a grid config: 1-D ``x``, ``y`` in its frame, 2-D ``theta1``, ``dtheta1``."""
    x, y = grids.axes(grid)
    th, dth = grids.points(grid)
    xn, yn = _AXIS_NAMES[grid["frame"]]
    return {
        "x": ("x", x, var_attrs(xn) | {"axis_name": xn}),
        "y": ("y", y, var_attrs(yn) | {"axis_name": yn}),
        "theta1": (("y", "x"), th, var_attrs("theta1")),
        "dtheta1": (("y", "x"), dth, var_attrs("dtheta1")),
    }


def lazy(shape, chunk, dtype):
    """A dask placeholder of ``shape`` chunked by ``chunk``: a template variable (never computed)."""
    import dask.array as da

    shape, chunk, dtype = tuple(map(int, shape)), tuple(map(int, chunk)), np.dtype(dtype)
    # Named by what determines it (zeros of that shape, chunks and dtype), as dask's token would be:
    # unnamed, dask tokenizes the array by pickling its chunk function, once per variable at the
    # start of every run.
    name = f"walkbasin-zeros-{dtype.str}-{'x'.join(map(str, shape))}-{'x'.join(map(str, chunk))}"
    return da.zeros(shape, dtype=dtype, chunks=chunk, name=name)
