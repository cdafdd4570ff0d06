"""param_sweep (task=crisis with ``sweep.parameter`` a model parameter): the crisis sweep along one
of the model's parameters at the slope ``gamma``: attractors over ``sweep.values`` (``sweep.n_values``
of them), the flips between them (period doublings or halvings) and the boundary crisis in
``sweep.parameter_bracket``. Wiring over :func:`walker.parameter_sweep`."""

from __future__ import annotations

import numpy as np

from ..config import integrator_settings, model_of
from .base import Stage, var

__all__ = ["STAGE", "build", "summary", "sweep_values"]


def sweep_values(s: dict) -> np.ndarray:
    """The values of the swept parameter (its unit)."""
    return np.linspace(s["values"][0], s["values"][1], s["n_values"])


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker import parameter_sweep

    s = cfg["sweep"]
    bracket = s["parameter_bracket"] or None
    r = parameter_sweep(
        s["parameter"],
        sweep_values(s),
        gamma=cfg["gamma"],
        model=model_of(cfg),
        n_transient=s["n_transient"],
        n_samples=s["n_samples"],
        crisis_bracket=bracket,
        crisis_tol=s["parameter_tol"],
        crisis_steps=s["crisis_steps"],
        crisis_seeds=s["crisis_seeds"],
        settings=integrator_settings(cfg["integrator"]),
    )
    name = s["parameter"]
    data = {
        "theta1": var(("value", "sample"), r.points[..., 0], "rad", "attractor theta1"),
        "dtheta1": var(("value", "sample"), r.points[..., 1], "rad / sqrt(l/g)", "attractor theta1'"),
        "period": var("value", r.period, "1", "period (0 = not periodic)"),
        "lyapunov": var("value", r.lyapunov, "1 / step", "largest Lyapunov exponent"),
        "fell": var("value", r.fell, "1", "no attractor found (the walker fell)"),
    }
    coords = {"value": var("value", r.values, "1", f"swept parameter {name}")}
    attrs = {
        "parameter": name,
        "flips": [float(f.value) for f in r.flips],
        "flip_periods": [int(f.period) for f in r.flips],
        "flip_stable_sides": [f.stable_side for f in r.flips],
        "crisis_lo": float(r.crisis.lo),
        "crisis_hi": float(r.crisis.hi),
        "crisis_survives": r.crisis.survives,
        "crisis_error": r.crisis.error,
        "crisis_criterion": r.criterion,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def summary(ds) -> dict:
    """The small JSON summary written next to the store."""
    keys = ("parameter", "flips", "flip_periods", "flip_stable_sides", "crisis_lo", "crisis_hi")
    return {k: ds.attrs[k] for k in (*keys, "crisis_survives", "crisis_error")}


STAGE = Stage(
    name="param_sweep",
    module_file=__file__,
    reads=(
        "gamma",
        "integrator",
        "sweep.parameter",
        "sweep.values",
        "sweep.n_values",
        "sweep.n_transient",
        "sweep.n_samples",
        "sweep.parameter_bracket",
        "sweep.parameter_tol",
        "sweep.crisis_steps",
        "sweep.crisis_seeds",
    ),
    per_gamma=True,
    build=build,
    summary=summary,
)
