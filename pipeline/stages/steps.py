"""steps: steps taken before falling from every grid point of T(H): D, S^-n(D), B (data contract).

Wiring over :func:`walker.count_steps_serial`, :func:`walker.plan_capture` (``steps.capture``: early
capture near the attractor stage's attractor) and :func:`walker.refine_tile` (``grid.refine > 1``:
boundary refinement inside each tile; ``grid.refine_audit > 0`` adds its audit).
"""

from __future__ import annotations

import numpy as np

import walker
from walker.tile_cost import tile_cost as estimate_cost

from ..config import grids, integrator_settings, model_of
from .base import Stage
from .steps_template import StepsContext, audit_probability, template

__all__ = ["STAGE", "StepsContext", "prepare", "capture_for", "tile", "tile_cost"]


def prepare(cfg: dict, inputs: dict) -> StepsContext:
    """The capture plan from the attractor store (an input only when ``steps.capture`` is on)."""
    s, att = cfg["steps"], inputs.get("attractor")
    settings, model = integrator_settings(cfg["integrator"]), model_of(cfg)
    if not s["capture"] or att is None or bool(att.attrs.get("fell", True)):
        from walker.capture_plan import NO_PLAN

        return StepsContext(NO_PLAN, settings, model)
    a = att.attrs
    periodic = int(a.get("period", 0)) > 0
    plan = walker.plan_capture(
        cfg["gamma"],
        s["n_max"],
        period=int(a.get("period", 0)),
        stable=bool(a.get("stable")),
        orbit_points=np.column_stack([a.get("orbit_theta1", []), a.get("orbit_dtheta1", [])]),
        orbit_jacobian=a.get("orbit_jacobian", []),
        samples=None if periodic else np.column_stack([att["theta1"].values, att["dtheta1"].values]),
        region=s["capture_region"],
        scale=s["capture_scale"],
        sample_radius=s["capture_sample_radius"],
        settings=settings,
        model=model,
    )
    return StepsContext(plan, settings, model)


def capture_for(cfg: dict, attractor_path: str | None):
    """The kernels' ``walker.CaptureIndex`` of :func:`prepare` with the attractor store at
    ``attractor_path`` (None: no capture) -- for benchmarks and tests that call walker directly."""
    from ..store import open_dataset

    return prepare(cfg, {"attractor": open_dataset(attractor_path)} if attractor_path else {}).plan.index


def _kernel(cfg: dict, ctx: StepsContext):
    def kernel(th, dth):
        return walker.count_steps_serial(
            th,
            dth,
            cfg["gamma"],
            cfg["steps"]["n_max"],
            settings=ctx.settings,
            capture=ctx.plan.index,
            model=ctx.model,
        )

    return kernel


def tile_cost(cfg: dict, ctx: StepsContext, window: dict) -> float:
    """The runner's estimate of a tile's cost, to start the costly ones first:
    :func:`walker.tile_cost.tile_cost` with this stage's kernel (seconds on a sample of a full grid's
    tile; boundary crossings on a refined one's)."""
    g, ys, xs = cfg["grid"], window["y"], window["x"]
    return estimate_cost(
        _kernel(cfg, ctx),
        lambda j, i: grids.points_at(g, j, i),
        (ys.start, ys.stop),
        (xs.start, xs.stop),
        g["refine"],
    )


def tile(cfg: dict, ctx: StepsContext, window: dict):
    import xarray as xr

    g, n_max = cfg["grid"], cfg["steps"]["n_max"]
    kernel, audit = _kernel(cfg, ctx), None
    if g["refine"] > 1:
        ys, xs = window["y"], window["x"]
        res = walker.refine_tile(
            lambda j, i: kernel(*grids.points_at(g, j, i)),
            lambda j, i: grids.points_at(g, j, i),
            (ys.start, ys.stop),
            (xs.start, xs.stop),
            g["refine"],
            g["refine_margin"],
            n_max,
            audit=audit_probability(g),
        )
        steps, fall, computed, audit = res.steps, res.fall, res.computed, res.audit
        th_end, dth_end = res.theta1_end, res.dtheta1_end
    else:
        steps, th_end, dth_end, fall = kernel(*grids.points(g, window))
        computed = np.ones(steps.shape, dtype=bool)
    d = ("y", "x")
    out = {
        "steps": (d, steps),
        "fall": (d, fall),
        "theta1_end": (d, th_end),
        "dtheta1_end": (d, dth_end),
        "in_basin": (d, steps >= n_max),
        "survived_check": (d, steps >= cfg["steps"]["basin_check"]),
        "computed": (d, computed),
    }
    if audit is not None and audit_probability(g):
        out["refine_audit"] = (d, audit)
    return xr.Dataset(out)


def _capture_inputs(cfg: dict) -> dict:
    # The attractor store is an input only when capture is on (so capture=false keys do not depend on it).
    return {"attractor": ("attractor", cfg)} if cfg["steps"]["capture"] else {}


STAGE = Stage(
    name="steps",
    module_file=__file__,
    reads=("gamma", "grid", "steps", "integrator"),
    prepare=prepare,
    template=template,
    tile=tile,
    extra_inputs=_capture_inputs,
    tile_cost=tile_cost,
)
