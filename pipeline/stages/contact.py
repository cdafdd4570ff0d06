"""contact: the closest approach of the attractor to the complement of B (the boundary crisis, paper
Fig. 13), measured by :func:`walker.metrics.measure_contact` from the steps store's nearest cells, and its
convergence in the number of attractor samples (:func:`walker.metrics.contact_convergence`).

The steps store says which rule B follows (its ``n_max`` and integrator attrs); the measurement
classifies every point it needs with that rule, without early capture. Per-sample distances to the
grid's cells outside B are kept too (``distance``): what the grid alone says.
"""

from __future__ import annotations

import json

import numpy as np

from ..config import integrator_settings, model_of
from .base import Stage

__all__ = ["STAGE", "build", "measure", "grid_inputs", "CONTACT_RULE", "SAMPLE_RULE"]

CONTACT_RULE = (
    "min_distance: |sample - outside| for an attractor sample and a point the plain rule (count_steps, "
    "no capture, n_max of the steps store) puts outside B, found by walker.metrics.closest_approach: "
    "local grids around the grid's closest approach, then bisection (bracket: min_distance_bracket); an "
    "upper bound on the samples' distance. min_distance_lower: no cell of the finest local grid "
    "(spacing: resolution) outside B is nearer than it plus spacing/sqrt(2). Over the stored samples only"
)

SAMPLE_RULE = (
    "min_distance_by_count: the nearest of the pairs measured (over all samples and over the first "
    "N / 2^k, down to walker.metrics.contact.MIN_COUNT; walker.metrics.contact_convergence) whose "
    "sample is among the first "
    "`count` attractor samples (consecutive iterates); never above min_distance at count N. "
    "samples_settled: the smallest count from which it stays within sample_tol of its value at N; "
    "samples_converged: the last doubling changed it by at most that (else more samples may bring it "
    "lower)"
)


def grid_inputs(steps, contact: dict) -> dict:
    """The keywords of :func:`walker.metrics.measure_contact` after the samples and gamma, read
    from the steps dataset ``steps`` (B, its cells, its ``n_max`` and integrator) and the
    ``contact`` config section."""
    keys = ("starts", "cells", "levels", "rays", "rel_tol")
    return {
        "in_basin": steps["in_basin"].values,
        "theta1": steps["theta1"].values,
        "dtheta1": steps["dtheta1"].values,
        "n_max": int(steps.attrs["n_max"]),
        "settings": integrator_settings(json.loads(steps.attrs["integrator"])),
        **{k: contact[k] for k in keys},
    }


def measure(steps, samples, gamma: float, contact: dict, model):
    """:func:`walker.metrics.measure_contact` of ``samples`` ((n, 2)) against the steps dataset
    ``steps`` at ``gamma`` for ``model`` (a ``walker.models.Model``): ``(grid nearest-complement
    result, walker.metrics.Contact)``."""
    from walker.metrics import measure_contact

    return measure_contact(samples, gamma=gamma, model=model, **grid_inputs(steps, contact))


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker.metrics import contact_convergence

    steps, att = inputs["steps"], inputs["attractor"]
    th, dth = att["theta1"].values, att["dtheta1"].values
    samples = np.column_stack([th, dth])
    model = model_of(cfg)
    near, c = measure(steps, samples, cfg["gamma"], cfg["contact"], model)
    conv = contact_convergence(
        samples, gamma=cfg["gamma"], full=c, model=model, **grid_inputs(steps, cfg["contact"])
    )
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
        "min_distance_by_count": (
            "count",
            conv.distance,
            {"units": rad, "long_name": "closest approach of the first `count` samples (see sample_rule)"},
        ),
        "min_distance_lower_by_count": (
            "count",
            conv.lower,
            {"units": rad, "long_name": "lower end of min_distance_by_count's error bar"},
        ),
        "min_distance_settled": v0(
            conv.settled_distance, rad, "min_distance at the count from which it stays within sample_tol"
        ),
        "min_distance_extrapolated": v0(
            conv.extrapolated, rad, "Aitken extrapolation of the last three counts (NaN: not geometric)"
        ),
        "local_in_basin": (
            ("local_y", "local_x"),
            c.local_in_basin,
            {"units": "1", "long_name": "B on the finest local grid"},
        ),
    }
    coords = {
        "local_x": ("local_x", c.local_x, {"units": rad, "long_name": "theta1 of the finest local grid"}),
        "local_y": ("local_y", c.local_y, {"units": omega, "long_name": "theta1' of the finest local grid"}),
        "count": ("count", conv.counts, {"units": "1", "long_name": "attractor samples used (the first)"}),
    }
    attrs = {
        "contact_rule": CONTACT_RULE,
        "resolution": float(c.spacing),
        "levels": int(c.levels),
        "evaluations": int(c.evaluations),
        "steps_grid": [int(s) for s in steps["steps"].shape],
        "steps_frame": str(steps.attrs["frame"]),
        "sample_rule": SAMPLE_RULE,
        "sample_tol": float(conv.tol),
        "samples_settled": int(conv.settled),
        "samples_converged": bool(conv.converged),
        "sample_measurements": int(conv.measured.sum()),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


STAGE = Stage(
    name="contact",
    module_file=__file__,
    reads=("gamma", "contact"),
    needs=("steps", "attractor"),
    build=build,
)
