"""terrain_map: on rough terrain at ``terrain.map_sigma``, the mean steps to fall and the probability
of surviving ``terrain.map_survive`` steps from every point of a grid of the window, over
``terrain.map_walkers`` walkers a point (walker.lifetime_map). Walker k of grid point p draws its
slopes from the stream p K + k of ``terrain.seed``: a point's values do not depend on the tiling.
"""

from __future__ import annotations

import numpy as np

from ..config import grids, integrator_settings, model_of, terrain_grid
from .base import Stage, Tiling
from .grid import coords, lazy

__all__ = ["STAGE", "template", "tile"]

READS = ("gamma", "grid.frame", "grid.u", "grid.v", "grid.theta1", "grid.dtheta1", "integrator")
READS += tuple(f"terrain.map_{k}" for k in ("sigma", "walkers", "survive", "n_max", "shape", "chunk"))
READS += ("terrain.seed",)


def template(cfg: dict, context=None) -> Tiling:
    import xarray as xr

    g, t = terrain_grid(cfg), cfg["terrain"]

    def var(dtype, units, long_name):
        return (("y", "x"), lazy(g["shape"], g["chunk"], dtype), {"units": units, "long_name": long_name})

    data = {
        "mean_steps": var("float64", "steps", "mean steps to fall (successful strides; capped at map_n_max)"),
        "sem_steps": var("float64", "steps", "standard error of mean_steps"),
        "p_survive": var("float64", "1", "fraction of walkers that took at least map_survive steps"),
        "n_censored": var(
            "int32", "1", "walkers still walking at map_n_max (mean_steps a lower bound there)"
        ),
    }
    attrs = {
        "frame": g["frame"],
        "sigma": float(t["map_sigma"]),
        "walkers": int(t["map_walkers"]),
        "map_survive": int(t["map_survive"]),
        "n_max": int(t["map_n_max"]),
        "seed": int(t["seed"]),
        "streams": "walker k of grid point p (flat C-order index over the whole grid) uses stream p K + k",
    }
    return Tiling(xr.Dataset(data, coords=coords(g), attrs=attrs), ("y", "x"), tuple(g["chunk"]))


def tile(cfg: dict, context, window: dict):
    import xarray as xr

    from walker import lifetime_map

    g, t = terrain_grid(cfg), cfg["terrain"]
    th, dth = grids.points(g, window)
    rows, cols = np.meshgrid(
        np.arange(window["y"].start, window["y"].stop),
        np.arange(window["x"].start, window["x"].stop),
        indexing="ij",
    )
    r = lifetime_map(
        th,
        dth,
        cfg["gamma"],
        t["map_sigma"],
        t["map_walkers"],
        t["map_survive"],
        point_index=rows * g["shape"][1] + cols,
        seed=t["seed"],
        n_max=t["map_n_max"],
        settings=integrator_settings(cfg["integrator"]),
        model=model_of(cfg),
        parallel=False,  # one level of parallelism: dask's threads
    )
    d = ("y", "x")
    return xr.Dataset(
        {
            "mean_steps": (d, r.mean_steps),
            "sem_steps": (d, r.sem_steps),
            "p_survive": (d, r.p_survive),
            "n_censored": (d, r.n_censored),
        }
    )


STAGE = Stage(
    name="terrain_map",
    module_file=__file__,
    reads=READS,
    template=template,
    tile=tile,
)
