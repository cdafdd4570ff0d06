"""contact: the closest approach of the attractor to the complement of B (the boundary crisis, paper
Fig. 13), measured by :func:`walker.metrics.closest_approach` from the steps store's nearest cell.

The steps store says which rule B follows (its ``n_max`` and integrator attrs); the measurement
classifies every point it needs with that rule, without early capture. Per-sample distances to the
grid's cells outside B are kept too (``distance``): what the grid alone says.
"""

from __future__ import annotations

import json

import numpy as np

from ..config import integrator_settings
from .base import Stage

__all__ = ["STAGE", "build", "measure", "CONTACT_RULE"]

CONTACT_RULE = (
    "min_distance: |sample - outside| for an attractor sample and a point the plain rule (count_steps, "
    "no capture, n_max of the steps store) puts outside B, found by walker.metrics.closest_approach: "
    "local grids around the grid's closest approach, then bisection (bracket: min_distance_bracket); an "
    "upper bound on the samples' distance. min_distance_lower: no cell of the finest local grid "
    "(spacing: resolution) outside B is nearer than it plus spacing/sqrt(2). Over the stored samples only"
)


def measure(steps, samples, gamma: float, contact: dict):
    """``(grid nearest-complement result, walker.metrics.Contact)`` of ``samples`` ((n, 2)) against
    the steps dataset ``steps`` at ``gamma``, with the ``contact`` config section."""
    from walker.metrics import closest_approach, distance_to_complement

    z = np.asarray(samples, dtype=float).reshape(-1, 2)
    z = z[np.all(np.isfinite(z), axis=1)]
    near = distance_to_complement(
        z[:, 0], z[:, 1], steps["in_basin"].values, steps["theta1"].values, steps["dtheta1"].values
    )
    settings = integrator_settings(json.loads(steps.attrs["integrator"]))
    found = [
        closest_approach(
            z,
            start,
            gamma,
            int(steps.attrs["n_max"]),
            cells=contact["cells"],
            levels=contact["levels"],
            rays=contact["rays"],
            rel_tol=contact["rel_tol"],
            settings=settings,
        )
        for start in candidates(near, contact["starts"])
    ]
    return near, min(found, key=lambda c: c.distance)


def candidates(near, n: int) -> list[tuple[float, float]]:
    """Up to ``n`` cells outside B to refine from: the nearest one to the samples, then the next
    nearest that lie at least twice the grid's distance from those chosen (another part of the
    boundary, where the grid may have missed a closer approach)."""
    order = np.argsort(near.distance)
    sep = 2.0 * float(near.distance[order[0]])
    out: list[tuple[float, float]] = []
    for k in order:
        q = (float(near.theta1[k]), float(near.dtheta1[k]))
        if all(np.hypot(q[0] - a, q[1] - b) >= sep for a, b in out):
            out.append(q)
            if len(out) == n:
                break
    return out


def build(cfg: dict, inputs: dict):
    import xarray as xr

    steps, att = inputs["steps"], inputs["attractor"]
    th, dth = att["theta1"].values, att["dtheta1"].values
    near, c = measure(steps, np.column_stack([th, dth]), cfg["gamma"], cfg["contact"])
    rad, omega = "rad", "rad / sqrt(l/g)"

    def v0(value, units, long_name):
        return ((), float(value), {"units": units, "long_name": long_name})

    data = {
        "theta1": ("sample", th, {"units": rad, "long_name": "theta1 of the attractor sample"}),
        "dtheta1": ("sample", dth, {"units": omega, "long_name": "theta1' of the attractor sample"}),
        "distance": (
            "sample",
            near.distance,
            {"units": rad, "long_name": "distance to the nearest grid cell outside B (section plane)"},
        ),
        "min_distance": v0(
            c.distance, rad, "closest approach of the samples to the complement of B (measured)"
        ),
        "min_distance_lower": v0(c.lower, rad, "lower end of min_distance's error bar (see contact_rule)"),
        "min_distance_bracket": v0(c.bracket, rad, "last bisection interval of min_distance"),
        "min_distance_grid": v0(near.distance.min(), rad, "the steps grid's nearest cell centre outside B"),
        "contact_theta1": v0(c.sample[0], rad, "theta1 of the closest sample"),
        "contact_dtheta1": v0(c.sample[1], omega, "theta1' of the closest sample"),
        "boundary_theta1": v0(c.outside[0], rad, "theta1 of the nearest point found outside B"),
        "boundary_dtheta1": v0(c.outside[1], omega, "theta1' of the nearest point found outside B"),
        "inside_theta1": v0(c.inside[0], rad, "theta1 of the bracket's end in B"),
        "inside_dtheta1": v0(c.inside[1], omega, "theta1' of the bracket's end in B"),
        "local_in_basin": (
            ("local_y", "local_x"),
            c.local_in_basin,
            {"units": "1", "long_name": "B on the finest local grid"},
        ),
    }
    coords = {
        "local_x": ("local_x", c.local_x, {"units": rad, "long_name": "theta1 of the finest local grid"}),
        "local_y": ("local_y", c.local_y, {"units": omega, "long_name": "theta1' of the finest local grid"}),
    }
    attrs = {
        "contact_rule": CONTACT_RULE,
        "resolution": float(c.spacing),
        "levels": int(c.levels),
        "evaluations": int(c.evaluations),
        "steps_grid": [int(s) for s in steps["steps"].shape],
        "steps_frame": str(steps.attrs["frame"]),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


STAGE = Stage(
    name="contact",
    module_file=__file__,
    reads=("gamma", "contact"),
    needs=("steps", "attractor"),
    build=build,
)
