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

from ..config import model_of, with_overrides, with_terrain_grid
from ..engine import Runner
from ..figures import FIGURES, label_model, save, show
from ..report import write_json, write_report
from ..store import open_dataset
from .report_numbers import REPORT_GAMMAS, crisis_numbers, per_gamma_numbers

__all__ = ["draw_all", "draw_specs", "figure_jobs", "need_config", "need_jobs", "store_grid"]

log = logging.getLogger("pipeline")


def need_config(cfg: dict, need) -> dict:
    """The config that makes the store of one figure need: its gamma and its grid (a preset's name,
    ``"terrain"`` for the rough-terrain map's own grid, None for the config's)."""
    if need.grid == "terrain":
        return with_terrain_grid(with_overrides(cfg, need.gamma))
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
        "reason": shown.reason,  # why a value or error above is null (None when none is)
        "note": number.note,
        "how": number.how,
        "store": path,
        "stage": number.need.stage,
        "gamma": number.need.gamma,
        "grid": store_grid(ds),
    }


def _titles(fig) -> list[str]:
    return [t for ax in fig.axes for t in (ax.get_title(), ax.get_title("left")) if t]


def _selection(cfg: dict) -> tuple[list, dict, dict]:
    """``(specs, per_gamma, crisis)`` of task=figures: every figure of the paper (or those in
    ``figures.only``) and, when all are drawn, the report's numbers per slope and of the crisis."""
    only = set(cfg["figures"]["only"])
    specs = [spec for spec in FIGURES if not only or spec.name in only]
    per_gamma = {} if only else {f"{g:g}": per_gamma_numbers(g) for g in REPORT_GAMMAS}
    return specs, per_gamma, {} if only else crisis_numbers()


def need_jobs(cfg: dict, specs, per_gamma: dict, crisis: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store :func:`draw_specs` opens for these arguments, in the order
    it opens them (each once)."""
    needs = [n for spec in specs for n in spec.needs]
    needs += [number.need for row in per_gamma.values() for number in row.values()]
    needs += [number.need for number in crisis.values()]
    return [(n.stage, need_config(cfg, n)) for n in dict.fromkeys(needs)]


def figure_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store task=figures opens (:func:`need_jobs` of its selection)."""
    return need_jobs(cfg, *_selection(cfg))


def draw_all(runner: Runner, cfg: dict, run_dir: str) -> list[dict]:
    """Draw every figure of the paper (or those in ``figures.only``) into ``<run_dir>/figures``, then
    write ``report.json`` and ``report.html`` with the key numbers per slope and of the crisis."""
    specs, per_gamma, crisis = _selection(cfg)
    return draw_specs(runner, cfg, specs, run_dir, per_gamma, crisis)


def draw_specs(runner: Runner, cfg: dict, specs, run_dir: str, per_gamma: dict, crisis: dict) -> list[dict]:
    """Draw ``specs`` into ``<run_dir>/figures`` (computing the stores they need), then write
    ``report.json`` and ``report.html``: the figures' numbers, ``per_gamma`` (``{gamma: {key:
    Number}}``) and ``crisis`` (``{key: Number}``), each read from its store."""
    figdir = os.path.join(run_dir, "figures")
    entries, failed, opened = [], [], {}

    def open_need(need):
        res = runner.ensure(need.stage, need_config(cfg, need))
        if res.path not in opened:
            opened[res.path] = open_dataset(res.path)
        return res.path, opened[res.path]

    def record(number):
        path, ds = open_need(number.need)
        return _record(number, show(number, {number.need: ds}), path, ds)

    for spec in specs:
        data, paths = {}, {}
        for need in spec.needs:
            paths[need], data[need] = open_need(need)
        t0 = time.perf_counter()
        try:
            shown = {k: show(n, data) for k, n in spec.numbers.items()}
            fig = spec.draw(data, shown)
            label_model(fig, data.values())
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
    model = model_of(cfg)
    report = {
        "model": {"name": model.name, "params": model.params, "label": model.label()},
        "figures": entries,
        "per gamma": {g: {k: record(n) for k, n in row.items()} for g, row in per_gamma.items()},
        "crisis": {k: record(n) for k, n in crisis.items()},
        "not drawn": failed,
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
