"""The tasks: which stores to ensure, in order, then what to make of them.

basin:   every per-gamma data stage for ``gamma`` (or each of ``experiment.gammas``) on ``grid``
         (and on each preset of ``experiment.grids``).
crisis:  the sweep over gamma (bifurcation diagram, period doublings, boundary crisis).
figures: the stores the figures need (computing what is missing), then the figures and the report.
paper:   basin over the experiment's gammas and grids, crisis, figures.
metrics-table: the metrics store for ``gamma`` (or each of ``experiment.gammas``) on ``grid``, then
         ``metrics_table.csv`` / ``.md`` (one row per gamma) in the run directory.
terrain: rough terrain for ``gamma`` (or each of ``experiment.gammas``): lifetimes over
         ``terrain.sigmas`` by Monte Carlo and Markov chain, the map, then its figures and report.
"""

from __future__ import annotations

from ..config import ConfigError, validate, with_overrides
from ..config.checks import fail, suggestion
from ..engine import Executor, Runner
from .basin import basin, basin_jobs, crisis, gammas
from .metrics_table import metrics_table

# The tasks that draw (pipeline.tasks.figures, pipeline.tasks.terrain) are imported when a task
# needs them: they import matplotlib, which every other run (task=basin, --help, a config error)
# would pay for at start-up.

__all__ = [
    "run_task",
    "check_plan",
    "derived_configs",
    "basin",
    "basin_jobs",
    "crisis",
    "gammas",
    "metrics_table",
]


def derived_configs(cfg: dict) -> list[dict]:
    """Every config the task will run a stage under besides ``cfg`` itself: other slopes, grid
    presets of the experiment, the figures' grids, the sweep's distance grids."""
    from ..stages import STAGES

    task, out = cfg["task"], []
    if task in ("basin", "paper"):
        out += [c for _, c in basin_jobs(cfg)]
    if task == "metrics-table":
        out += [with_overrides(cfg, g) for g in gammas(cfg)]
    if task in ("crisis", "paper"):
        out += [c for _, c in STAGES["sweep"].inputs(cfg).values()]
    if task in ("figures", "paper"):
        from ..figures import FIGURES
        from .figures import need_config

        out += [need_config(cfg, n) for spec in FIGURES for n in spec.needs]
    if task == "terrain":
        from .terrain import terrain_jobs

        out += [c for _, c in terrain_jobs(cfg)]
    return out


def _check_figure_names(only) -> None:
    from ..figures import FIGURES

    names = [spec.name for spec in FIGURES]
    for name in only:
        if name not in names:
            allowed = "names of pipeline.figures.FIGURES: " + " | ".join(names) + suggestion(name, names)
            fail("figures.only", allowed, name)


def check_plan(cfg: dict) -> None:
    """What the config check cannot know below this layer, before anything is written:
    ``figures.only`` names figures that exist, and every config the task derives (other slopes and
    grid presets) is valid too. :class:`~pipeline.config.ConfigError` (one line) otherwise."""
    if cfg["figures"]["only"]:
        _check_figure_names(cfg["figures"]["only"])
    seen = set()
    for c in derived_configs(cfg):
        tag = (c["gamma"], repr(c["grid"]))
        if tag in seen:
            continue
        seen.add(tag)
        try:
            validate(c, preflight=False)
        except ConfigError as exc:
            where = f"gamma={c['gamma']:g} on a {c['grid']['shape']} grid"
            raise ConfigError(f"{exc} [in this task's job for {where}]") from None


# Keys that steer a run rather than what a store holds: never "unused".
RUN_KEYS = ("task", "stages", "output", "dask", "figures", "experiment", "hydra")


def _value(cfg: dict, dotted: str):
    for part in dotted.split("."):
        if not isinstance(cfg, dict) or part not in cfg:
            return KeyError
        cfg = cfg[part]
    return cfg


def unused_overrides(cfg: dict, overrides, jobs) -> list[str]:
    """The command-line ``overrides`` that no store of the run read with the value given: the
    stores a task makes under configs of its own (the sweep's slopes, a figure's grid preset) do not
    read the user's ``gamma`` or ``grid``. ``jobs``: the runner's ``(stage, config)`` list."""
    from ..stages import STAGES

    out = []
    for o in overrides:
        key, eq, _ = o.lstrip("+").partition("=")
        if not eq or o.startswith("~") or key.split(".")[0] in RUN_KEYS:
            continue
        mine = _value(cfg, key)

        def reads(stage, key=key):
            return any(
                key == r or key.startswith(r + ".") or r.startswith(key + ".") for r in STAGES[stage].reads
            )

        if not any(reads(stage) and _value(c, key) == mine for stage, c in jobs):
            out.append(o)
    return out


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
            crisis(runner, cfg)
        if task == "metrics-table":
            metrics_table(runner, cfg, run_dir)
        if task in ("figures", "paper"):
            from .figures import draw_all

            draw_all(runner, cfg, run_dir)
        if task == "terrain":
            from .terrain import terrain

            terrain(runner, cfg, run_dir)
    finally:
        ex.close()
    return runner
