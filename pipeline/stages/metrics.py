"""metrics: numbers for "thin and fractal-like" from one steps store (areas, alpha, basin entropy, widths).

Wiring over :func:`walker.metrics.grid_metrics` (its docstring and ``ERROR_RULE`` say what each
number is), plus, on a refined steps store, how much of it was computed and what its
audit found (:func:`walker.audit_summary`). A JSON copy of the scalars is written next to the store.
"""

from __future__ import annotations

import math

from ..config import model_of
from .base import Stage, json_float, scalar_summary

__all__ = ["STAGE", "build", "summary"]

AREA = "rad^2 / sqrt(l/g)"


def _v0(val, units, long_name):
    return ((), val, {"units": units, "long_name": long_name})


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker.metrics import grid_metrics
    from walker.metrics.grid_metrics import CLASS_RULE, ERROR_RULE

    ds, m = inputs["steps"], cfg["metrics"]
    x, y, frame = ds["x"].values, ds["y"].values, ds.attrs["frame"]
    r = grid_metrics(
        ds["steps"].values,
        ds["in_basin"].values,
        x,
        y,
        frame,
        cfg["gamma"],
        n_preimages=m["n_preimages"],
        n_classes=m["n_classes"],
        entropy_box=m["entropy_box"],
        n_bins=m["n_bins"],
        alpha_fit=m["alpha_fit"],
        alpha_tol=m["alpha_tol"],
        model=model_of(cfg),
    )
    fit, ent = r.fit, r.entropy

    def along(name, values, units, long_name):
        return (name, values, {"units": units, "long_name": long_name})

    data = {
        **_refinement_vars(ds),
        "area_D": _v0(r.area_D, AREA, "area of D (section coordinates)"),
        "area_D_err": _v0(r.area_D_err, AREA, "grid-convergence error of area_D (see error_rule)"),
        "area_B": _v0(r.area_B, AREA, "area of B (section coordinates)"),
        "area_B_err": _v0(r.area_B_err, AREA, "grid-convergence error of area_B (see error_rule)"),
        "area_S": along("n", r.area_S, AREA, "area of S^-n(D) (steps >= n + 1)"),
        "area_S_err": along("n", r.area_S_err, AREA, "error of area_S"),
        "alpha": _v0(fit.alpha, "1", "uncertainty exponent of the boundary of B"),
        "alpha_stderr": _v0(fit.stderr, "1", "standard error of alpha (least squares)"),
        "alpha_grid_err": _v0(
            r.alpha_grid_err, "1", "grid-convergence error of alpha, |alpha_h - alpha_2h| (see error_rule)"
        ),
        "alpha_all": _v0(r.fit_all.alpha, "1", "alpha fitted on every shift with f > 0"),
        "alpha_all_stderr": _v0(r.fit_all.stderr, "1", "standard error of alpha_all"),
        "dimension": _v0(fit.dimension, "1", "box-counting dimension of the boundary of B, 2 - alpha"),
        "f_prefactor": _v0(r.f_prefactor, "1", "prefactor of f = prefactor eps^alpha (on fit_range)"),
        "f_eps": along("eps", fit.f, "1", "fraction of eps-uncertain points of B"),
        "S_b": _v0(ent.S_b, "nat", "basin entropy (labels: see entropy_classes)"),
        "S_bb": _v0(ent.S_bb, "nat", "boundary basin entropy"),
        "fractal": _v0(ent.fractal, "1", "S_bb > ln 2 (sufficient test for a fractal boundary)"),
        "width_D": along(
            "v", r.width_D["width"], "rad", "mean width of D normal to W^cs (area / arc length)"
        ),
        "width_B": along(
            "v", r.width_B["width"], "rad", "mean width of B normal to W^cs (area / arc length)"
        ),
        "extent_D": along("v", r.width_D["extent"], "rad", "extent of D across W^cs"),
        "extent_B": along("v", r.width_B["extent"], "rad", "extent of B across W^cs"),
        "clipped_D": along("v", r.width_D["clipped"], "1", "D leaves the grid's window in this bin"),
        "clipped_B": along("v", r.width_B["clipped"], "1", "B leaves the grid's window in this bin"),
    }
    coords = {
        "n": along("n", r.n, "1", "pre-image order n of S^-n(D)"),
        "eps": along("eps", fit.eps, "rad", "shift eps (k grid spacings along x)"),
        "v": along("v", r.v, "rad", "v = theta1 - theta1' along W^cs"),
        "theta1_bin": along("v", r.width_D["theta1"], "rad", "theta1 of the bin centre"),
    }
    attrs = {
        "frame": frame,
        "grid_shape": [int(s) for s in ds["steps"].shape],
        "fit_range": list(fit.fit_range),
        "fit_k": list(r.fit_k),
        "alpha_fit": str(m["alpha_fit"]),
        "alpha_tol": float(m["alpha_tol"]),
        "error_rule": ERROR_RULE,
        "entropy_classes": CLASS_RULE,
        "n_classes": int(m["n_classes"]),
        "entropy_box": int(m["entropy_box"]),
        "n_boxes": ent.n_boxes,
        "n_boundary_boxes": ent.n_boundary_boxes,
        "ln2": math.log(2.0),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _refinement_vars(ds) -> dict:
    """Scalars saying how much of a refined steps store was computed and what its audit found."""
    if int(ds.attrs.get("refine", 1)) <= 1:
        return {}
    from walker.refine import audit_summary

    out = {"computed_fraction": _v0(float(ds["computed"].values.mean()), "1", "fraction of points computed")}
    if "refine_audit" in ds:
        a = audit_summary(ds["refine_audit"].values, float(ds.attrs["refine_audit"]))
        out["audit_wrong_fraction"] = _v0(a.grid_fraction, "1", "estimated fraction refinement got wrong")
        out["audit_wrong_fraction_upper"] = _v0(
            a.grid_fraction_upper, "1", f"one-sided {a.confidence:.0%} upper bound of audit_wrong_fraction"
        )
        out["audit_drawn"] = _v0(a.drawn, "1", "filled points the audit computed")
        out["audit_wrong"] = _v0(a.wrong, "1", "of which had been filled with a wrong label")
    return out


def summary(ds) -> dict:
    """The scalars of a metrics store (JSON next to it)."""
    keys = (
        "fit_range",
        "fit_k",
        "alpha_fit",
        "alpha_tol",
        "n_boxes",
        "n_boundary_boxes",
        "error_rule",
        "entropy_classes",
    )
    out = scalar_summary(ds, ("grid_shape", *keys))
    for name in ("area_S", "area_S_err"):
        out[name] = {str(int(n)): json_float(a) for n, a in zip(ds["n"].values, ds[name].values, strict=True)}
    return out


STAGE = Stage(
    name="metrics",
    module_file=__file__,
    reads=("gamma", "metrics"),
    needs=("steps",),
    build=build,
    summary=summary,
)
