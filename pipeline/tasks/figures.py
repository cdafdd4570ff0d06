"""task=figures: open the stores each figure needs (computing what is missing), draw, save, report.

Figures are cheap and always redrawn, and figure options (``figures.*``) enter no data stage's key,
so changing them recomputes no data. The figures themselves (``pipeline.figures.FIGURES``) only
read datasets and draw.
"""

from __future__ import annotations

import logging
import os
import time

from ..config import with_overrides
from ..engine import Runner
from ..figures import FIGURES, save
from ..report import key_numbers, write_report
from ..store import open_dataset

__all__ = ["draw_all", "need_config"]

log = logging.getLogger("pipeline")


def need_config(cfg: dict, need) -> dict:
    """The config that makes the store of one figure need: its gamma and its grid preset."""
    grid = need.grid if need.grid not in (None, "preimage") else None
    return with_overrides(cfg, need.gamma, grid)


def draw_all(runner: Runner, cfg: dict, run_dir: str) -> list[dict]:
    """Draw every figure (or those in ``figures.only``) into ``<run_dir>/figures`` and write the report."""
    only = set(cfg["figures"]["only"])
    figdir = os.path.join(run_dir, "figures")
    entries, data_all, results, failed = [], {}, {}, []
    for spec in FIGURES:
        if only and spec.name not in only:
            continue
        data, stores = {}, []
        for need in spec.needs:
            res = runner.ensure(need.stage, need_config(cfg, need))
            results[need] = res
            data[need] = open_dataset(res.path)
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
    if failed:
        summary["not drawn"] = {"failed": failed}
    report = write_report(run_dir, entries, summary)
    log.info("report     %d figures -> %s", len(entries), report)
    if failed:
        raise RuntimeError(f"{len(failed)} figure(s) failed: " + "; ".join(failed))
    return entries
