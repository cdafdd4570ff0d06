"""contact: distance from the attractor's samples to the complement of B (boundary crisis, Fig. 15)."""

from __future__ import annotations

from .base import Stage


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    from walker.metrics import distance_to_complement

    steps, att = inputs["steps"], inputs["attractor"]
    th, dth = att["theta1"].values, att["dtheta1"].values
    near = distance_to_complement(
        th, dth, steps["in_basin"].values, steps["theta1"].values, steps["dtheta1"].values
    )
    k = int(np.argmin(near.distance)) if near.distance.size else -1

    def pick(a):
        return float(a[k]) if k >= 0 else float("nan")

    rad, omega = "rad", "rad / sqrt(l/g)"
    return xr.Dataset(
        {
            "theta1": ("sample", th, {"units": rad, "long_name": "theta1 of the attractor sample"}),
            "dtheta1": ("sample", dth, {"units": omega, "long_name": "theta1' of the attractor sample"}),
            "distance": (
                "sample",
                near.distance,
                {"units": "rad", "long_name": "distance to the nearest grid cell outside B (section plane)"},
            ),
            "min_distance": ((), pick(near.distance), {"units": "rad", "long_name": "smallest distance"}),
            "contact_theta1": ((), pick(th), {"units": rad, "long_name": "theta1 of the closest sample"}),
            "contact_dtheta1": (
                (),
                pick(dth),
                {"units": omega, "long_name": "theta1' of the closest sample"},
            ),
            "boundary_theta1": (
                (),
                pick(near.theta1),
                {"units": rad, "long_name": "theta1 of the nearest cell outside B"},
            ),
            "boundary_dtheta1": (
                (),
                pick(near.dtheta1),
                {"units": omega, "long_name": "theta1' of the nearest cell outside B"},
            ),
        },
        attrs={"resolution_note": "distances to cell centres: resolved to about half a grid cell"},
    )


STAGE = Stage(
    name="contact",
    module_file=__file__,
    reads=("gamma",),
    needs=("steps", "attractor"),
    build=build,
)

__all__ = ["STAGE", "build"]
