"""task=basin and task=crisis: which (stage, gamma, grid) stores to ensure, in order."""

from __future__ import annotations

from ..config import BASIN_STAGES, with_overrides
from ..engine import Runner
from ..stages import STAGES

__all__ = ["gammas", "basin_jobs", "basin", "crisis"]


def gammas(cfg: dict) -> list[float]:
    """The slopes a task covers: ``experiment.gammas``, or ``gamma`` when that is empty."""
    return list(cfg["experiment"]["gammas"]) or [cfg["gamma"]]


def basin_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store of task=basin: each stage of ``stages`` (empty: all of
    :data:`~pipeline.config.BASIN_STAGES`) that applies, for each slope, on ``grid`` and on each preset
    of ``experiment.grids``."""
    names = [n for n in BASIN_STAGES if not cfg["stages"] or n in cfg["stages"]]
    out = []
    for gamma in gammas(cfg):
        for grid in [None, *cfg["experiment"]["grids"]]:
            c = with_overrides(cfg, gamma, grid)
            out += [(name, c) for name in names if STAGES[name].applies(c)]
    return out


def basin(runner: Runner, cfg: dict) -> None:
    for name, c in basin_jobs(cfg):
        runner.ensure(name, c)


def crisis_stage(cfg: dict) -> str:
    """The stage of task=crisis: the slope sweep, or the sweep along a model parameter."""
    return "sweep" if cfg["sweep"]["parameter"] == "gamma" else "param_sweep"


def crisis(runner: Runner, cfg: dict, run_dir: str | None = None) -> None:
    stage = crisis_stage(cfg)
    res = runner.ensure(stage, cfg)
    if stage == "param_sweep" and run_dir is not None:
        from ..figures.param_sweep import draw_param_sweep  # matplotlib: only when drawing
        from ..store import open_dataset

        draw_param_sweep(open_dataset(res.path), cfg["gamma"], f"{run_dir}/figures")
