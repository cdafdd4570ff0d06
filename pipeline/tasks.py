"""The tasks ``task=basin | crisis | figures | paper``: which (stage, gamma, grid) to ensure, in order.

basin:   every per-gamma data stage for ``gamma`` (or each of ``experiment.gammas``) on ``grid``
         (and on each preset of ``experiment.grids``).
crisis:  the sweep over gamma (bifurcation diagram, period doublings, boundary crisis).
figures: the stores the figures need (computing what is missing), then the figures and the report.
paper:   basin over the experiment's gammas and grids, crisis, figures.
metrics-table: the metrics store for ``gamma`` (or each of ``experiment.gammas``) on ``grid``, then
         ``metrics_table.csv`` / ``.md`` (one row per gamma) in the run directory.
"""

from __future__ import annotations

import copy
import logging

from omegaconf import OmegaConf

from .grids import load_grid
from .stages import STAGES

__all__ = ["BASIN_STAGES", "with_overrides", "run_task", "basin", "crisis", "metrics_table"]

log = logging.getLogger("pipeline")

# Per-gamma data stages of task=basin, in order (a stage whose walker functions are missing is skipped).
BASIN_STAGES = ("steps", "attractor", "manifolds", "preimage", "linearized", "contact", "metrics")


def with_overrides(cfg: dict, gamma: float | None = None, grid: str | None = None) -> dict:
    """A copy of the plain config with another gamma and/or grid preset.

    ``experiment.grid_override`` (a preset name) keeps each preset's frame and window but takes the
    override's ``shape`` and ``chunk``: the paper preset on tiny grids, same pictures, coarser.
    """
    out = copy.deepcopy(cfg)
    if gamma is not None:
        out["gamma"] = float(gamma)
    if grid is not None:
        out["grid"] = load_grid(grid)
        override = cfg["experiment"]["grid_override"]
        if override:
            small = load_grid(override)
            out["grid"].update(shape=small["shape"], chunk=small["chunk"])
    return out


def _gammas(cfg):
    return list(cfg["experiment"]["gammas"]) or [cfg["gamma"]]


def basin(runner, cfg: dict) -> None:
    grids = [None, *cfg["experiment"]["grids"]]
    names = [n for n in BASIN_STAGES if not cfg["stages"] or n in cfg["stages"]]
    for gamma in _gammas(cfg):
        for grid in grids:
            c = with_overrides(cfg, gamma, grid)
            for name in names:
                if name in STAGES and STAGES[name].available() and STAGES[name].applies(c):
                    runner.ensure(name, c)
    missing = [n for n in BASIN_STAGES if n not in STAGES or not STAGES[n].available()]
    if missing:
        log.warning("skipped stages (their walker functions are not available yet): %s", ", ".join(missing))


def crisis(runner, cfg: dict) -> None:
    if "sweep" in STAGES and STAGES["sweep"].available():
        runner.ensure("sweep", cfg)
    else:
        log.warning("task=crisis: the sweep stage needs walker.bifurcation, which is not available")


def metrics_table(runner, cfg: dict, run_dir: str) -> tuple[str, str]:
    """Metrics for every gamma (computing what is missing), then the table in ``run_dir``."""
    from .results import open_path
    from .stages.metrics import table_rows, write_table

    data = {}
    for gamma in _gammas(cfg):
        data[float(gamma)] = open_path(runner.ensure("metrics", with_overrides(cfg, gamma)).path)
    paths = write_table(table_rows(data), run_dir)
    log.info("metrics table: %s, %s", *paths)
    return paths


def run_task(cfg, run_dir: str) -> list:
    """Run ``cfg.task`` (a validated DictConfig); returns the :class:`~pipeline.run.Result` list."""
    from .execute import Executor
    from .run import Runner

    c = OmegaConf.to_container(cfg, resolve=True)
    ex = Executor(c["dask"]["address"], c["dask"]["num_workers"])
    runner = Runner(ex)
    try:
        task = c["task"]
        if task in ("basin", "paper"):
            basin(runner, c)
        if task in ("crisis", "paper"):
            crisis(runner, c)
        if task == "metrics-table":
            metrics_table(runner, c, run_dir)
        if task in ("figures", "paper"):
            from .stages.figures import draw_all

            draw_all(runner, c, run_dir)
    finally:
        ex.close()
    return runner.results
