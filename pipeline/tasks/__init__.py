"""The tasks: which stores to ensure, in order, then what to make of them.

basin:   every per-gamma data stage for ``gamma`` (or each of ``experiment.gammas``) on ``grid``
         (and on each preset of ``experiment.grids``).
crisis:  the sweep over gamma (bifurcation diagram, period doublings, boundary crisis).
figures: the stores the figures need (computing what is missing), then the figures and the report.
paper:   basin over the experiment's gammas and grids, crisis, figures.
metrics-table: the metrics store for ``gamma`` (or each of ``experiment.gammas``) on ``grid``, then
         ``metrics_table.csv`` / ``.md`` (one row per gamma) in the run directory.
design:  the controlled walker's parameters in the box ``design.*`` that maximize
         ``design.objective`` at ``gamma`` (pipeline.tasks.design).
robustness: for ``gamma`` (or each of ``experiment.gammas``) the robustness store (outcome map, Wada
         test, fatal perturbation and push, GSN, local basin stability) and the rough-terrain store at
         ``robustness.sigma``, then its figures and report (pipeline.tasks.robustness).
terrain: rough terrain for ``gamma`` (or each of ``experiment.gammas``): lifetimes over
         ``terrain.sigmas`` by Monte Carlo and Markov chain, the map, then its figures and report.
"""

from __future__ import annotations

from ..engine import Executor, Runner
from .basin import basin, basin_jobs, crisis, gammas
from .metrics_table import metrics_table
from .plan import check_plan, derived_configs, plan, read_sections, task_jobs, unused_overrides
from .summary import run_summary, store_label, unused_line

# The tasks that draw (pipeline.tasks.figures, pipeline.tasks.terrain) are imported when a task
# needs them: they import matplotlib, which every other run (task=basin, --help, a config error)
# would pay for at start-up.

__all__ = [
    "run_task",
    "check_plan",
    "derived_configs",
    "plan",
    "read_sections",
    "task_jobs",
    "unused_overrides",
    "run_summary",
    "store_label",
    "unused_line",
    "basin",
    "basin_jobs",
    "crisis",
    "gammas",
    "metrics_table",
]


def run_task(cfg: dict, run_dir: str) -> Runner:
    """Run ``cfg["task"]`` (a validated plain config); returns the :class:`~pipeline.engine.Runner`
    (its ``results``: a :class:`~pipeline.engine.Result` per store; ``jobs``: what it ensured)."""
    ex = Executor(cfg["dask"]["address"], cfg["dask"]["num_workers"])
    runner = Runner(ex)
    try:
        task = cfg["task"]
        if task in ("basin", "paper"):
            basin(runner, cfg)
        if task in ("crisis", "paper"):
            crisis(runner, cfg, run_dir)
        if task == "metrics-table":
            metrics_table(runner, cfg, run_dir)
        if task in ("figures", "paper"):
            from .figures import draw_all

            draw_all(runner, cfg, run_dir)
        if task == "terrain":
            from .terrain import terrain

            terrain(runner, cfg, run_dir)
        if task == "robustness":
            from .robustness import robustness

            robustness(runner, cfg, run_dir)
        if task == "design":
            from .design import design

            design(runner, cfg, run_dir)
    finally:
        ex.close()
    return runner
