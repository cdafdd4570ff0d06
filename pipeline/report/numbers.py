"""The key numbers of the report, from the stores the figures were drawn from."""

from __future__ import annotations

import os

__all__ = ["key_numbers"]


def _multipliers(ds) -> str:
    re_, im = ds.attrs.get("multipliers_real", []), ds.attrs.get("multipliers_imag", [])
    if not len(re_):
        return "-"
    return ", ".join(f"{complex(a, b):.5g}" for a, b in zip(re_, im, strict=False))


def key_numbers(data: dict, results: dict | None = None) -> dict:
    """Key numbers for the report, from the opened stores (steps, attractor, metrics, contact, sweep)
    and, when given, how each store was obtained (``results``: Need -> pipeline.engine.Result)."""
    per_gamma: dict = {}
    out: dict = {}
    for need, ds in data.items():
        if need.gamma is not None:
            row = per_gamma.setdefault(f"gamma={need.gamma:g}", {})
        if need.stage == "attractor":
            row.update(
                period=int(ds.attrs["period"]),
                lyapunov=float(ds.attrs["lyapunov"]),
                multipliers=_multipliers(ds),
            )
        elif need.stage in ("metrics", "contact"):
            for name in ("area_D", "area_B", "alpha", "min_distance"):
                if name in ds and ds[name].ndim == 0:
                    label = f"{name} (section units)" if name.startswith("area") else name
                    row[label] = float(ds[name].values)
        elif need.stage == "steps" and need.grid in ("rotated", "section"):
            rows, cols = ds.sizes["y"], ds.sizes["x"]
            row[f"grid ({need.grid})"] = f"{rows}x{cols}, n_max={ds.attrs['n_max']}"
            row[f"B fraction of the {need.grid} window"] = float(ds["in_basin"].values.mean())
        elif need.stage == "sweep":
            out["crisis"] = {
                k: ds.attrs[k] for k in ("gamma_c", "gamma_c_lo", "gamma_c_hi", "period_doublings")
            }
    if per_gamma:
        out["per gamma"] = dict(sorted(per_gamma.items()))
    if results:
        out["stores (how obtained in this run)"] = {
            os.path.basename(r.path): {"stage": r.stage, "status": r.status, "seconds": round(r.seconds, 2)}
            for r in sorted(results.values(), key=lambda r: (r.stage, str(r.gamma), r.path))
        }
    return out
