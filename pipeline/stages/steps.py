"""steps: steps taken before falling from every grid point of T(H), D, S^-n(D) and B (data contract)."""

from __future__ import annotations

import json

from .. import grids
from .base import Stage, Tiling

BASIN_RULE = "in_basin = steps == n_max (walked n_max steps, hence also basin_check: the two counts agree)"


def template(cfg: dict) -> Tiling:
    import xarray as xr

    import walker

    g, s = cfg["grid"], cfg["steps"]
    shape, chunk = g["shape"], g["chunk"]

    def var(dtype, units, long_name, **extra):
        return (
            ("y", "x"),
            grids.lazy(shape, chunk, dtype),
            {"units": units, "long_name": long_name, **extra},
        )

    ds = xr.Dataset(
        {
            "steps": var("int16", "1", "steps taken before falling, capped at n_max"),
            "fall": var(
                "int8", "1", "cause code of the fall (0 = still walking)", flag_meanings="see fall_codes"
            ),
            "theta1_end": var("float64", "rad", "theta1 where the orbit stopped or was capped"),
            "dtheta1_end": var("float64", "rad / sqrt(l/g)", "theta1' where the orbit stopped or was capped"),
            "in_basin": var("bool", "1", "in the basin B (paper's rule, see basin_rule)"),
            "survived_check": var("bool", "1", "walked at least basin_check steps"),
        },
        coords=grids.coords(g),
        attrs={
            "frame": g["frame"],
            "n_max": s["n_max"],
            "basin_check": s["basin_check"],
            "basin_rule": BASIN_RULE,
            "fall_codes": json.dumps({str(k): v for k, v in walker.FALL_CAUSES.items()}),
            "integrator": json.dumps(cfg["integrator"], sort_keys=True),
            "t_max": cfg["integrator"]["t_max"],
        },
    )
    return Tiling(ds, ("y", "x"), tuple(chunk))


def tile(cfg: dict, inputs: dict, window: dict):
    import xarray as xr

    import walker

    th, dth = grids.points(cfg["grid"], window)
    n_max = cfg["steps"]["n_max"]
    steps, th_end, dth_end, fall = walker.count_steps_serial(
        th, dth, cfg["gamma"], n_max, settings=grids.settings(cfg["integrator"])
    )
    dims = ("y", "x")
    return xr.Dataset(
        {
            "steps": (dims, steps),
            "fall": (dims, fall),
            "theta1_end": (dims, th_end),
            "dtheta1_end": (dims, dth_end),
            "in_basin": (dims, steps >= n_max),
            "survived_check": (dims, steps >= cfg["steps"]["basin_check"]),
        }
    )


STAGE = Stage(
    name="steps",
    module_file=__file__,
    reads=("gamma", "grid", "steps", "integrator"),
    template=template,
    tile=tile,
)

__all__ = ["STAGE", "BASIN_RULE", "template", "tile"]
