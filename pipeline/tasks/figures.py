"""task=figures: open the stores each figure needs (computing what is missing), draw, save, report.

Figures are cheap and always redrawn, and figure options (``figures.*``) enter no data stage's key,
so changing them recomputes no data. The figures themselves (``pipeline.figures.FIGURES``) only read
datasets and draw. Every number a figure prints is one of its declared :class:`~pipeline.figures.Number`
s, computed here from the stores it draws and written, with the store and its grid, to
``report.json``; ``report.html`` is made from that file.
"""

from __future__ import annotations

import logging
import os
import time

import numpy as np

from ..config import with_overrides
from ..engine import Runner
from ..figures import FIGURES, save, show
from ..report import write_json, write_report
from ..store import open_dataset
from .report_numbers import REPORT_GAMMAS, crisis_numbers, per_gamma_numbers, report_needs

__all__ = ["draw_all", "need_config", "store_grid"]

log = logging.getLogger("pipeline")


def need_config(cfg: dict, need) -> dict:
    """The config that makes the store of one figure need: its gamma and its grid preset."""
    grid = need.grid if need.grid not in (None, "preimage") else None
    return with_overrides(cfg, need.gamma, grid)


def store_grid(ds) -> dict:
    """What a store's numbers are good to: its grid (frame, shape, window) or its samples."""
    stage = ds.attrs.get("stage")
    if stage in ("steps", "preimage"):
        x, y = np.asarray(ds["x"].values), np.asarray(ds["y"].values)
        hx, hy = 0.5 * (x[1] - x[0]), 0.5 * (y[1] - y[0])
        window = [[float(x[0] - hx), float(x[-1] + hx)], [float(y[0] - hy), float(y[-1] + hy)]]
        return {"frame": ds.attrs.get("frame"), "shape": [int(y.size), int(x.size)], "window": window}
    if stage == "metrics":
        return {"frame": ds.attrs.get("frame"), "shape": ds.attrs.get("grid_shape")}
    if stage == "contact":
        return {"steps grid": ds.attrs.get("steps_grid"), "resolution (rad)": ds.attrs.get("resolution")}
    if stage == "attractor":
        return {"samples": int(ds.sizes.get("sample", 0))}
    if stage == "sweep":
        return {"slopes": int(ds.sizes.get("gamma", 0))}
    return {}


def _jsonable(v):
    if isinstance(v, complex):
        return [v.real, v.imag]
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if np.isfinite(v) else None
    return v


def _record(number, shown, path, ds) -> dict:
    """One number of report.json: what it is, its value and text, and the store and grid it came from."""
    return {
        "label": number.label,
        "value": _jsonable(shown.value),
        "lower": _jsonable(shown.lower),
        "upper": _jsonable(shown.upper),
        "error": _jsonable(shown.error),
        "units": number.units,
        "text": shown.text,
        "note": number.note,
        "how": number.how,
        "store": path,
        "stage": number.need.stage,
        "gamma": number.need.gamma,
        "grid": store_grid(ds),
    }


def _titles(fig) -> list[str]:
    return [t for ax in fig.axes for t in (ax.get_title(), ax.get_title("left")) if t]


def draw_all(runner: Runner, cfg: dict, run_dir: str) -> list[dict]:
    """Draw every figure (or those in ``figures.only``) into ``<run_dir>/figures``, then write
    ``report.json`` and ``report.html``."""
    only = set(cfg["figures"]["only"])
    figdir = os.path.join(run_dir, "figures")
    entries, failed, opened = [], [], {}

    def open_need(need):
        res = runner.ensure(need.stage, need_config(cfg, need))
        if res.path not in opened:
            opened[res.path] = open_dataset(res.path)
        return res.path, opened[res.path]

    for spec in FIGURES:
        if only and spec.name not in only:
            continue
        data, paths = {}, {}
        for need in spec.needs:
            paths[need], data[need] = open_need(need)
        t0 = time.perf_counter()
        try:
            shown = {k: show(n, data) for k, n in spec.numbers.items()}
            fig = spec.draw(data, shown)
            files = save(fig, figdir, spec.name, dpi=cfg["figures"]["dpi"], formats=cfg["figures"]["formats"])
        except Exception as exc:  # one broken figure must not hide the others; reported below
            failed.append(f"{spec.name}: {type(exc).__name__}: {exc}")
            log.error("figure %s failed: %s: %s", spec.name, type(exc).__name__, exc)
            continue
        numbers = {k: _record(n, shown[k], paths[n.need], data[n.need]) for k, n in spec.numbers.items()}
        entries.append(
            {
                "name": spec.name,
                "caption": spec.caption,
                "files": [str(f) for f in files],
                "stores": list(dict.fromkeys(paths.values())),
                "titles": _titles(fig),
                "numbers": numbers,
            }
        )
        log.info("figure     %s: drawn in %.2f s -> %s", spec.name, time.perf_counter() - t0, files[0])
    report = {"figures": entries, "per gamma": {}, "crisis": {}, "not drawn": failed}
    if not only:  # the report's own numbers: every slope the paper's figures draw
        data = {}
        paths = {}
        for need in report_needs():
            paths[need], data[need] = open_need(need)
        for g in REPORT_GAMMAS:
            nums = per_gamma_numbers(g)
            report["per gamma"][f"{g:g}"] = {
                k: _record(n, show(n, data), paths[n.need], data[n.need]) for k, n in nums.items()
            }
        report["crisis"] = {
            k: _record(n, show(n, data), paths[n.need], data[n.need]) for k, n in crisis_numbers().items()
        }
    report["stores"] = {
        os.path.basename(r.path): {
            "stage": r.stage,
            "gamma": r.gamma,
            "status": r.status,
            "seconds": round(r.seconds, 2),
        }
        for r in sorted(runner.results, key=lambda r: (r.stage, str(r.gamma), r.path))
    }
    json_path = write_json(run_dir, report)
    html = write_report(run_dir, report)
    log.info("report     %d figures -> %s, %s", len(entries), html, json_path)
    if failed:
        raise RuntimeError(f"{len(failed)} figure(s) failed: " + "; ".join(failed))
    return entries
