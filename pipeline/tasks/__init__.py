"""The tasks: which stores to ensure, in order, then what to make of them.

basin:   every per-gamma data stage for ``gamma`` (or each of ``experiment.gammas``) on ``grid``
         (and on each preset of ``experiment.grids``).
crisis:  the sweep over gamma (bifurcation diagram, period doublings, boundary crisis).
figures: the stores the figures need (computing what is missing), then the figures and the report.
paper:   basin over the experiment's gammas and grids, crisis, figures.
metrics-table: the metrics store for ``gamma`` (or each of ``experiment.gammas``) on ``grid``, then
         ``metrics_table.csv`` / ``.md`` (one row per gamma) in the run directory.
"""

from __future__ import annotations

from ..config.checks import fail, suggestion
from ..engine import Executor, Runner
from .basin import basin, basin_jobs, crisis, gammas
from .figures import draw_all
from .metrics_table import metrics_table

__all__ = ["run_task", "check_plan", "basin", "basin_jobs", "crisis", "draw_all", "gammas", "metrics_table"]


def check_plan(cfg: dict) -> None:
    """What the config check cannot know below this layer: ``figures.only`` names figures that
    exist. :class:`~pipeline.config.ConfigError` (one line) otherwise."""
    from ..figures import FIGURES

    names = [spec.name for spec in FIGURES]
    for name in cfg["figures"]["only"]:
        if name not in names:
            fail(
                "figures.only",
                "names of pipeline.figures.FIGURES: " + " | ".join(names) + suggestion(name, names),
                name,
            )


def run_task(cfg: dict, run_dir: str) -> list:
    """Run ``cfg["task"]`` (a validated plain config); returns the :class:`~pipeline.engine.Result` list."""
    ex = Executor(cfg["dask"]["address"], cfg["dask"]["num_workers"])
    runner = Runner(ex)
    try:
        task = cfg["task"]
        if task in ("basin", "paper"):
            basin(runner, cfg)
        if task in ("crisis", "paper"):
            crisis(runner, cfg)
        if task == "metrics-table":
            metrics_table(runner, cfg, run_dir)
        if task in ("figures", "paper"):
            draw_all(runner, cfg, run_dir)
    finally:
        ex.close()
    return runner.results
