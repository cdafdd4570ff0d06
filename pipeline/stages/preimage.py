"""preimage: T^-1(D) on a grid of heelstrike coordinates (theta1-, theta1'-) of H (paper Fig. 10)."""

from __future__ import annotations

import walker

from ..config import integrator_settings, model_of
from .base import Stage, Tiling
from .grid import lazy


def _axes(p: dict):
    """Cell-centre axes (theta1-, theta1'-) of the heelstrike grid."""
    return walker.grid.axes(p["theta1"], p["dtheta1"], p["shape"])


def template(cfg: dict, context=None) -> Tiling:
    import xarray as xr

    p = cfg["preimage"]
    x, y = _axes(p)
    shape, chunk = p["shape"], p["chunk"]
    ds = xr.Dataset(
        {
            "in_preimage": (
                ("y", "x"),
                lazy(shape, chunk, "bool"),
                {"units": "1", "long_name": "in T^-1(D): T(point) takes at least one step"},
            ),
            "steps_after": (
                ("y", "x"),
                lazy(shape, chunk, "int16"),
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


def tile(cfg: dict, context, window: dict):
    import numpy as np
    import xarray as xr

    x, y = _axes(cfg["preimage"])
    xx, yy = np.meshgrid(x[window["x"]], y[window["y"]])
    th, dth = walker.jump_points(xx, yy, cfg["gamma"], model=model_of(cfg))
    settings = integrator_settings(cfg["integrator"])
    steps, _, _, _ = walker.count_steps_serial(
        th, dth, cfg["gamma"], cfg["preimage"]["n_max"], settings=settings, model=model_of(cfg)
    )
    return xr.Dataset({"in_preimage": (("y", "x"), steps >= 1), "steps_after": (("y", "x"), steps)})


STAGE = Stage(
    name="preimage",
    module_file=__file__,
    reads=("gamma", "preimage", "integrator"),
    template=template,
    tile=tile,
)

__all__ = ["STAGE", "template", "tile"]
