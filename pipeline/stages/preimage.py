"""preimage: T^-1(D) on a grid of heelstrike coordinates (theta1-, theta1'-) of H (paper Fig. 10)."""

from __future__ import annotations

from .. import grids
from .base import Stage, Tiling


def _axes(p: dict):
    import numpy as np

    rows, cols = p["shape"]
    (x0, x1), (y0, y1) = p["theta1"], p["dtheta1"]
    x = x0 + (np.arange(cols) + 0.5) * ((x1 - x0) / cols)
    y = y0 + (np.arange(rows) + 0.5) * ((y1 - y0) / rows)
    return x, y


def jump_points(theta1_minus, dtheta1_minus):
    """Jump T on arrays (paper eq. 6): ``(theta1+, theta1'+) = (-theta1-, theta1'- cos 2 theta1-)``."""
    import numpy as np

    return -theta1_minus, dtheta1_minus * np.cos(2.0 * theta1_minus)


def template(cfg: dict) -> Tiling:
    import xarray as xr

    p = cfg["preimage"]
    x, y = _axes(p)
    shape, chunk = p["shape"], p["chunk"]
    ds = xr.Dataset(
        {
            "in_preimage": (
                ("y", "x"),
                grids.lazy(shape, chunk, "bool"),
                {"units": "1", "long_name": "in T^-1(D): T(point) takes at least one step"},
            ),
            "steps_after": (
                ("y", "x"),
                grids.lazy(shape, chunk, "int16"),
                {"units": "1", "long_name": "steps taken from T(point), capped at preimage.n_max"},
            ),
        },
        coords={
            "x": (
                "x",
                x,
                {"units": "rad", "long_name": "pre-impact stance angle theta1-", "axis_name": "theta1-"},
            ),
            "y": (
                "y",
                y,
                {
                    "units": "rad / sqrt(l/g)",
                    "long_name": "pre-impact rate theta1'-",
                    "axis_name": "dtheta1-",
                },
            ),
        },
        attrs={"frame": "heelstrike", "n_max": p["n_max"]},
    )
    return Tiling(ds, ("y", "x"), tuple(chunk))


def tile(cfg: dict, inputs: dict, window: dict):
    import numpy as np
    import xarray as xr

    import walker

    x, y = _axes(cfg["preimage"])
    xx, yy = np.meshgrid(x[window["x"]], y[window["y"]])
    th, dth = jump_points(xx, yy)
    steps, _, _, _ = walker.count_steps_serial(
        th, dth, cfg["gamma"], cfg["preimage"]["n_max"], settings=grids.settings(cfg["integrator"])
    )
    return xr.Dataset({"in_preimage": (("y", "x"), steps >= 1), "steps_after": (("y", "x"), steps)})


STAGE = Stage(
    name="preimage",
    module_file=__file__,
    reads=("gamma", "preimage", "integrator"),
    template=template,
    tile=tile,
)

__all__ = ["STAGE", "jump_points", "template", "tile"]
