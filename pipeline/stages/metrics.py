"""metrics: numbers for "thin and fractal-like" from one steps store (areas, alpha, basin entropy, widths).

Per gamma (on the steps store's grid), all from :mod:`walker.metrics`:

- **areas** (section coordinates, rad^2 / sqrt(l/g)) of D (steps >= 1), B (``in_basin``) and
  S^-n(D) (steps >= n + 1, n = 1..``metrics.n_preimages``), each with a grid-convergence error
  ``|A_h - A_2h|``: ``A_2h`` is the area counted on the every-2nd-point subgrid of the same store
  (same window, spacing 2h; ``walker.metrics.area_with_error`` without extrapolation);
- the **uncertainty exponent** alpha of the boundary of B (two colours: B / not B; shifts of
  ``walker.metrics.default_ks`` pixels, least-squares fit of log f on log eps over the largest
  linear region of that curve, ``walker.metrics.linear_region`` with ``metrics.alpha_tol``, or over
  every shift with f > 0 for ``metrics.alpha_fit=all``; the fit interval ``fit_range`` in eps and
  ``fit_k`` in pixels), its standard error, the box-counting dimension ``2 - alpha``, its
  grid-convergence error ``alpha_grid_err = |alpha_h - alpha_2h|`` (the same fit on the
  every-2nd-point subgrid: shifts of 1 to min(shape)/16 of its points, so eps from 2 dx to the same
  largest eps), and ``alpha_all``, the fit over every shift whatever ``alpha_fit`` says: B is thin,
  so f(eps) saturates once eps nears its width, and the difference shows how much that bends it;
- the **basin entropy** S_b and boundary basin entropy S_bb (Daza et al. 2016) on boxes of
  ``metrics.entropy_box`` points, with labels ``walker.metrics.step_classes(steps, in_basin, K)``,
  K = ``metrics.n_classes``: ``k`` = falls after k steps (k = 0..K-1), ``K`` = falls after >= K
  steps, ``K + 1`` = in B; ``fractal`` = S_bb > ln 2 (Daza's sufficient test for a fractal boundary);
- the **widths** of D and of B across W^cs along it (``walker.metrics.width_profile``, ``n_bins``
  bins in theta1, reported against v = theta1 - theta1' on W^cs).

- on a refined steps store (``grid.refine > 1``), ``computed_fraction`` (where the kernel ran) and,
  with its audit (``grid.refine_audit > 0``), ``audit_wrong_fraction`` and
  ``audit_wrong_fraction_upper``: the estimated fraction of the grid that refinement alone got
  wrong, with its 95 % bound (:func:`pipeline.refine.audit_summary`) -- how far to trust the rest.

A JSON copy of the scalars is written next to the store (``<store>.summary.json``);
:func:`table_rows` / :func:`write_table` make the cross-gamma table of ``task=metrics-table``.
"""

from __future__ import annotations

import math

from .base import Stage

CLASS_NOTE = (
    "step_classes(steps, in_basin, K): label k = falls after k steps (k = 0..K-1), K = falls after "
    ">= K steps, K + 1 = in B"
)
ERROR_NOTE = (
    "area error = |A_h - A_2h|, alpha_grid_err = |alpha_h - alpha_2h|: the 2h values from the "
    "every-2nd-point subgrid of the same grid (alpha: same fit rule, shifts of 1 to min(shape)/16 points)"
)
TABLE_COLUMNS = (
    "gamma",
    "grid",
    "area_D",
    "area_D_err",
    "area_B",
    "area_B_err",
    "alpha",
    "alpha_stderr",
    "alpha_grid_err",
    "alpha_all",
    "dimension",
    "S_b",
    "S_bb",
    "fractal",
    "computed_fraction",
    "audit_wrong_fraction_upper",
)


def _available() -> bool:
    try:
        import walker.metrics  # noqa: F401
    except ImportError:
        return False
    return True


def measure(steps, in_basin, x, y, frame: str, gamma: float, m: dict) -> dict:
    """Every number of the store from plain arrays (``steps``, ``in_basin`` on the grid ``x``, ``y``)."""
    import numpy as np

    import walker
    from walker import metrics as wm

    steps = np.asarray(steps)
    in_b = np.asarray(in_basin, dtype=bool)

    def area(mask):
        return wm.area_with_error(mask, x, y, mask[::2, ::2], x[::2], y[::2], frame)

    n_pre = int(m["n_preimages"])
    a_d, e_d = area(steps >= 1)
    a_b, e_b = area(in_b)
    pre = [area(steps >= n + 1) for n in range(1, n_pre + 1)]
    ks = wm.default_ks(in_b.shape)
    dx = float(x[1] - x[0])
    rule = "linear" if m["alpha_fit"] == "linear" else None  # uncertainty_exponent's fit_range
    tol = float(m["alpha_tol"])

    f = wm.uncertainty_fraction(in_b, ks)  # measured once, fitted twice

    def exponent(fit_range):
        try:
            return wm.fit_uncertainty(ks, dx, f, fit_range=fit_range, tol=tol)
        except ValueError:  # B empty or without boundary on this grid: no exponent
            return wm.UncertaintyFit(math.nan, math.nan, ks * dx, f, (math.nan, math.nan))

    fit_all = exponent(None)
    fit = exponent(rule) if rule else fit_all
    try:  # the same fit on the every-2nd-point subgrid (spacing 2 dx, the same largest eps)
        alpha_2h = wm.uncertainty_exponent(in_b[::2, ::2], 2 * dx, fit_range=rule, tol=tol).alpha
    except ValueError:  # too small, or no boundary there
        alpha_2h = math.nan
    # the fitted line through the points it was fitted on
    ok = (fit.eps >= fit.fit_range[0]) & (fit.eps <= fit.fit_range[1])
    pref = (
        float(np.exp(np.mean(np.log(fit.f[ok]) - fit.alpha * np.log(fit.eps[ok]))))
        if ok.any() and math.isfinite(fit.alpha)
        else math.nan
    )
    k_used = ks[ok] if ok.any() else np.array([0])
    ent = wm.basin_entropy(wm.step_classes(steps, in_b, int(m["n_classes"])), int(m["entropy_box"]))
    wd = wm.width_profile(steps >= 1, x, y, frame, gamma, int(m["n_bins"]))
    wb = wm.width_profile(in_b, x, y, frame, gamma, int(m["n_bins"]))
    return {
        "area_D": a_d,
        "area_D_err": e_d,
        "area_B": a_b,
        "area_B_err": e_b,
        "n": np.arange(1, n_pre + 1),
        "area_S": np.array([p[0] for p in pre], dtype=float),
        "area_S_err": np.array([p[1] for p in pre], dtype=float),
        "fit": fit,
        "fit_all": fit_all,
        "alpha_grid_err": abs(fit.alpha - alpha_2h),
        "fit_k": (int(k_used.min()), int(k_used.max())),
        "f_prefactor": pref,
        "entropy": ent,
        "width_D": wd,
        "width_B": wb,
        "v": wd["theta1"] - walker.wcs(wd["theta1"], gamma),
    }


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from ..results import open_path

    ds = open_path(inputs["steps"])
    x, y, frame = ds["x"].values, ds["y"].values, ds.attrs["frame"]
    r = measure(ds["steps"].values, ds["in_basin"].values, x, y, frame, cfg["gamma"], cfg["metrics"])
    fit, ent = r["fit"], r["entropy"]
    area_u = "rad^2 / sqrt(l/g)"

    def v0(val, units, long_name):
        return ((), val, {"units": units, "long_name": long_name})

    refined = _refinement_vars(ds, v0)
    return xr.Dataset(
        {
            **refined,
            "area_D": v0(r["area_D"], area_u, "area of D (section coordinates)"),
            "area_D_err": v0(r["area_D_err"], area_u, "grid-convergence error of area_D (see error_rule)"),
            "area_B": v0(r["area_B"], area_u, "area of B (section coordinates)"),
            "area_B_err": v0(r["area_B_err"], area_u, "grid-convergence error of area_B (see error_rule)"),
            "area_S": ("n", r["area_S"], {"units": area_u, "long_name": "area of S^-n(D) (steps >= n + 1)"}),
            "area_S_err": ("n", r["area_S_err"], {"units": area_u, "long_name": "error of area_S"}),
            "alpha": v0(fit.alpha, "1", "uncertainty exponent of the boundary of B"),
            "alpha_stderr": v0(fit.stderr, "1", "standard error of alpha (least squares)"),
            "alpha_grid_err": v0(
                r["alpha_grid_err"],
                "1",
                "grid-convergence error of alpha, |alpha_h - alpha_2h| (see error_rule)",
            ),
            "alpha_all": v0(r["fit_all"].alpha, "1", "alpha fitted on every shift with f > 0"),
            "alpha_all_stderr": v0(r["fit_all"].stderr, "1", "standard error of alpha_all"),
            "dimension": v0(fit.dimension, "1", "box-counting dimension of the boundary of B, 2 - alpha"),
            "f_prefactor": v0(r["f_prefactor"], "1", "prefactor of f = prefactor eps^alpha (on fit_range)"),
            "f_eps": ("eps", fit.f, {"units": "1", "long_name": "fraction of eps-uncertain points of B"}),
            "S_b": v0(ent.S_b, "nat", "basin entropy (labels: see entropy_classes)"),
            "S_bb": v0(ent.S_bb, "nat", "boundary basin entropy"),
            "fractal": v0(ent.fractal, "1", "S_bb > ln 2 (sufficient test for a fractal boundary)"),
            "width_D": ("v", r["width_D"]["width"], {"units": "rad", "long_name": "width of D across W^cs"}),
            "width_B": ("v", r["width_B"]["width"], {"units": "rad", "long_name": "width of B across W^cs"}),
            "extent_D": (
                "v",
                r["width_D"]["extent"],
                {"units": "rad", "long_name": "extent of D across W^cs"},
            ),
            "extent_B": (
                "v",
                r["width_B"]["extent"],
                {"units": "rad", "long_name": "extent of B across W^cs"},
            ),
        },
        coords={
            "n": ("n", r["n"], {"units": "1", "long_name": "pre-image order n of S^-n(D)"}),
            "eps": ("eps", fit.eps, {"units": "rad", "long_name": "shift eps (k grid spacings along x)"}),
            "v": ("v", r["v"], {"units": "rad", "long_name": "v = theta1 - theta1' along W^cs"}),
            "theta1_bin": (
                "v",
                r["width_D"]["theta1"],
                {"units": "rad", "long_name": "theta1 of the bin centre"},
            ),
        },
        attrs={
            "frame": frame,
            "grid_shape": [int(s) for s in ds["steps"].shape],
            "fit_range": list(fit.fit_range),
            "fit_k": list(r["fit_k"]),
            "alpha_fit": str(cfg["metrics"]["alpha_fit"]),
            "alpha_tol": float(cfg["metrics"]["alpha_tol"]),
            "error_rule": ERROR_NOTE,
            "entropy_classes": CLASS_NOTE,
            "n_classes": int(cfg["metrics"]["n_classes"]),
            "entropy_box": int(cfg["metrics"]["entropy_box"]),
            "n_boxes": ent.n_boxes,
            "n_boundary_boxes": ent.n_boundary_boxes,
            "ln2": math.log(2.0),
        },
    )


def _refinement_vars(ds, v0) -> dict:
    """Scalars saying how much of a refined steps store was computed and what its audit found."""
    if int(ds.attrs.get("refine", 1)) <= 1:
        return {}
    from ..refine import audit_summary

    out = {"computed_fraction": v0(float(ds["computed"].values.mean()), "1", "fraction of points computed")}
    if "refine_audit" in ds:
        a = audit_summary(ds["refine_audit"].values, float(ds.attrs["refine_audit"]))
        out["audit_wrong_fraction"] = v0(a.grid_fraction, "1", "estimated fraction refinement got wrong")
        out["audit_wrong_fraction_upper"] = v0(
            a.grid_fraction_upper, "1", f"one-sided {a.confidence:.0%} upper bound of audit_wrong_fraction"
        )
        out["audit_drawn"] = v0(a.drawn, "1", "filled points the audit computed")
        out["audit_wrong"] = v0(a.wrong, "1", "of which had been filled with a wrong label")
    return out


def _json_float(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None  # JSON has no NaN


def summary(ds) -> dict:
    """The scalars of a metrics store (JSON next to it)."""
    out = {"gamma": float(ds.attrs.get("gamma", math.nan)), "grid_shape": ds.attrs.get("grid_shape")}
    for name, var in ds.data_vars.items():
        if var.ndim == 0:
            val = var.values.item()
            out[name] = bool(val) if isinstance(val, bool) else _json_float(val)
    if "area_S" in ds:
        for name in ("area_S", "area_S_err"):
            out[name] = {
                str(int(n)): _json_float(a) for n, a in zip(ds["n"].values, ds[name].values, strict=True)
            }
    for k in (
        "fit_range",
        "fit_k",
        "alpha_fit",
        "alpha_tol",
        "n_boxes",
        "n_boundary_boxes",
        "error_rule",
        "entropy_classes",
    ):
        if k in ds.attrs:
            out[k] = ds.attrs[k]
    return out


def table_rows(datasets: dict) -> list[dict]:
    """One row (:data:`TABLE_COLUMNS`) per metrics store; ``datasets``: gamma -> dataset."""
    rows = []
    for gamma in sorted(datasets):
        ds = datasets[gamma]
        shape = "x".join(str(n) for n in ds.attrs.get("grid_shape", []))
        row = {"gamma": float(gamma), "grid": f"{ds.attrs.get('frame', '')} {shape}".strip()}
        for col in TABLE_COLUMNS[2:]:
            row[col] = ds[col].values.item() if col in ds else math.nan
        rows.append(row)
    return rows


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def write_table(rows: list[dict], outdir) -> tuple[str, str]:
    """``metrics_table.csv`` and ``metrics_table.md`` in ``outdir``; returns both paths."""
    import csv
    import os

    os.makedirs(outdir, exist_ok=True)
    csv_path, md_path = os.path.join(outdir, "metrics_table.csv"), os.path.join(outdir, "metrics_table.md")
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=TABLE_COLUMNS)
        w.writeheader()
        w.writerows(rows)
    lines = ["| " + " | ".join(TABLE_COLUMNS) + " |", "|" + "---|" * len(TABLE_COLUMNS)]
    lines += ["| " + " | ".join(_fmt(r[c]) for c in TABLE_COLUMNS) + " |" for r in rows]
    with open(md_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return csv_path, md_path


STAGE = Stage(
    name="metrics",
    module_file=__file__,
    reads=("gamma", "metrics"),
    needs=("steps",),
    build=build,
    available=_available,
    summary=summary,
)

__all__ = ["STAGE", "TABLE_COLUMNS", "build", "measure", "summary", "table_rows", "write_table"]
