"""The steps store's template: its variables, coordinates and the attrs that say how it was made.

One source for the layout of ``steps`` stores (``docs/data.md`` describes it); the tiles of
:mod:`pipeline.stages.steps` fill its variables.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, NamedTuple

import walker
from walker.refine import AUDIT_RULE, REFINE_RULE

from .base import Tiling
from .grid import coords, lazy

if TYPE_CHECKING:  # walker.capture_plan loads the kernels: only where a plan is made
    from walker.capture_plan import CapturePlan
    from walker.models import Model

__all__ = ["BASIN_RULE", "StepsContext", "audit_probability", "template"]

BASIN_RULE = "in_basin = steps == n_max (walked n_max steps, hence also basin_check: the two counts agree)"


class StepsContext(NamedTuple):
    """What every tile of one steps run shares: the capture plan, the integrator settings and the
    walker model (``walker.models.Model``)."""

    plan: CapturePlan
    settings: walker.IntegratorSettings
    model: Model


def audit_probability(grid: dict) -> float:
    """The audit's probability: ``grid.refine_audit`` when refinement is on, else 0."""
    return float(grid["refine_audit"]) if grid["refine"] > 1 else 0.0


def template(cfg: dict, ctx: StepsContext) -> Tiling:
    import xarray as xr

    g, s, cap = cfg["grid"], cfg["steps"], ctx.plan
    audit, reg, orbit = audit_probability(g), ctx.plan.regions, cap.kind == "orbit"

    def var(dtype, units, long_name, **extra):
        return (
            ("y", "x"),
            lazy(g["shape"], g["chunk"], dtype),
            {"units": units, "long_name": long_name, **extra},
        )

    data = {
        "steps": var("int16", "1", "steps taken before falling, capped at n_max"),
        "fall": var(
            "int8", "1", "cause code of the fall (0 = still walking)", flag_meanings="see fall_codes"
        ),
        "theta1_end": var("float64", "rad", "theta1 where the orbit stopped or was capped"),
        "dtheta1_end": var("float64", "rad / sqrt(l/g)", "theta1' where the orbit stopped or was capped"),
        "in_basin": var("bool", "1", "in the basin B (paper's rule, see basin_rule)"),
        "survived_check": var("bool", "1", "walked at least basin_check steps"),
        "computed": var(
            "bool",
            "1",
            "the kernel ran for this point (False: filled by boundary refinement, see refine_rule)",
        ),
    }
    if audit:
        data["refine_audit"] = var(
            "int8", "1", "refinement audit: 0 = not drawn, 1 = filled label right, 2 = wrong (audit_rule)"
        )
    attrs = {
        "frame": g["frame"],
        "n_max": s["n_max"],
        "basin_check": s["basin_check"],
        "basin_rule": BASIN_RULE,
        "fall_codes": json.dumps({str(k): v for k, v in walker.FALL_CAUSES.items()}),
        "integrator": json.dumps(cfg["integrator"], sort_keys=True),
        "t_max": cfg["integrator"]["t_max"],
        "capture": bool(s["capture"]),
        "capture_scale": float(s["capture_scale"]),
        "capture_sample_radius": float(s["capture_sample_radius"]),
        "capture_kind": cap.kind,
        "capture_region": s["capture_region"] if orbit else "",
        "capture_region_radii": [float(x) for x in reg.radii] if reg else [],
        "capture_region_bases": [float(x) for x in reg.bases.ravel()] if reg else [],
        "capture_horizon": int(reg.horizon) if reg else 0,
        "capture_radius": cap.radius,
        "capture_period": cap.period,
        "capture_samples": len(cap.points) if cap.kind == "samples" else 0,
        "capture_orbit_theta1": [float(p[0]) for p in cap.points] if orbit else [],
        "capture_orbit_dtheta1": [float(p[1]) for p in cap.points] if orbit else [],
        "capture_rule": cap.rule,
        "refine": int(g["refine"]),
        "refine_margin": int(g["refine_margin"]) if g["refine"] > 1 else 0,
        "refine_rule": REFINE_RULE if g["refine"] > 1 else "off: every point computed",
        "refine_audit": audit,
        **({"audit_rule": AUDIT_RULE} if audit else {}),
    }
    return Tiling(xr.Dataset(data, coords=coords(g), attrs=attrs), ("y", "x"), tuple(g["chunk"]))
