"""figures: open the stores each figure needs (computing what is missing), draw, save, report.

Not a store-making stage (it is not in the registry): figures are cheap and always redrawn, and
figure options (``figures.*``) enter no data stage's key, so changing them recomputes no data.
The figures themselves (``pipeline.figures.FIGURES``) only read datasets and draw.
"""

from __future__ import annotations

import logging
import os
import time

__all__ = ["draw_all", "need_config", "key_numbers"]

log = logging.getLogger("pipeline")


def need_config(cfg: dict, need) -> dict:
    """The config that makes the store of one figure need: its gamma and its grid preset."""
    from ..tasks import with_overrides

    grid = need.grid if need.grid not in (None, "preimage") else None
    return with_overrides(cfg, need.gamma, grid)


def _multipliers(ds) -> str:
    re_, im = ds.attrs.get("multipliers_real", []), ds.attrs.get("multipliers_imag", [])
    if not len(re_):
        return "-"
    return ", ".join(f"{complex(a, b):.5g}" for a, b in zip(re_, im, strict=False))


def key_numbers(data: dict, results: dict | None = None) -> dict:
    """Key numbers for the report, from the opened stores (steps, attractor, metrics, contact, sweep)
    and, when given, how each store was obtained (``results``: Need -> pipeline.run.Result)."""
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


def draw_all(runner, cfg: dict, run_dir: str) -> list[dict]:
    """Draw every figure (or those in ``figures.only``) into ``<run_dir>/figures`` and write the report."""
    from ..figures import FIGURES, save
    from ..report import write_report
    from ..results import open_path
    from . import STAGES

    only = set(cfg["figures"]["only"])
    figdir = os.path.join(run_dir, "figures")
    entries, data_all, results, failed, skipped = [], {}, {}, [], []
    for spec in FIGURES:
        if only and spec.name not in only:
            continue
        missing = [n.stage for n in spec.needs if n.stage not in STAGES or not STAGES[n.stage].available()]
        if missing:
            skipped.append(spec.name)
            log.warning("figure %s skipped: stages not available: %s", spec.name, ", ".join(missing))
            continue
        data, stores = {}, []
        for need in spec.needs:
            res = runner.ensure(need.stage, need_config(cfg, need))
            results[need] = res
            data[need] = open_path(res.path)
            stores.append(res.path)
        t0 = time.perf_counter()
        try:
            fig = spec.draw(data)
            paths = save(fig, figdir, spec.name, dpi=cfg["figures"]["dpi"])
        except Exception as exc:  # one broken figure must not hide the others; reported below
            failed.append(f"{spec.name}: {type(exc).__name__}: {exc}")
            log.error("figure %s failed: %s: %s", spec.name, type(exc).__name__, exc)
            continue
        data_all.update(data)
        entries.append(
            {
                "name": spec.name,
                "caption": spec.caption,
                "png": str(paths[0]),
                "pdf": str(paths[1]),
                "stores": stores,
            }
        )
        log.info("figure     %s: drawn in %.2f s -> %s", spec.name, time.perf_counter() - t0, paths[0])
    summary = key_numbers(data_all, results)
    if failed or skipped:
        summary["not drawn"] = {"failed": failed, "skipped": skipped}
    report = write_report(run_dir, entries, summary)
    log.info("report     %d figures -> %s", len(entries), report)
    if failed:
        raise RuntimeError(f"{len(failed)} figure(s) failed: " + "; ".join(failed))
    return entries
