"""What a task will do, known before it runs: the stores it ensures (inputs included), the config
sections they read, the configs it derives, and the command-line overrides none of them reads."""

from __future__ import annotations

from ..config import ConfigError, validate
from ..config.checks import fail, suggestion
from ..config.grids import FIGURE_TASKS
from ..config.keys import known_keys
from ..config.validate import check_sections
from ..stages import STAGES
from .basin import basin_jobs, crisis_stage
from .metrics_table import metrics_jobs

__all__ = [
    "task_jobs",
    "plan",
    "read_sections",
    "derived_configs",
    "check_plan",
    "RUN_KEYS",
    "unused_overrides",
]


def task_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store ``cfg["task"]`` ensures or opens itself, in its order (the
    stores those read are :func:`plan`'s)."""
    task, out = cfg["task"], []
    if task in ("basin", "paper"):
        out += basin_jobs(cfg)
    if task in ("crisis", "paper"):
        out.append((crisis_stage(cfg), cfg))
    if task == "metrics-table":
        out += metrics_jobs(cfg)
    if task in FIGURE_TASKS:
        from .figures import figure_jobs  # matplotlib: only for the tasks that draw

        out += figure_jobs(cfg)
    if task == "terrain":
        from .terrain import terrain_plan

        out += terrain_plan(cfg)
    if task == "robustness":
        from .robustness import robustness_plan

        out += robustness_plan(cfg)
    if task == "design":
        from .design import design_jobs

        out += design_jobs(cfg)
    return out


def plan(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store the task will ensure, each input before the store that
    reads it: the ``jobs`` list of the :class:`~pipeline.engine.Runner` that runs it, known before."""
    out: list[tuple[str, dict]] = []

    def visit(name: str, c: dict) -> None:
        for n, ci in STAGES[name].inputs(c).values():
            visit(n, ci)
        out.append((name, c))

    for name, c in task_jobs(cfg):
        visit(name, c)
    return out


def read_sections(cfg: dict) -> set[str]:
    """The config sections the stores of the task read (``"grid"``, ``"metrics"``, ...: each stage's
    ``reads``, the stages it needs included). Each stage's sections are checked
    (:func:`~pipeline.config.validate.check_sections`, :class:`ConfigError`) before its inputs are
    listed from them: a sweep of 10^12 slopes is refused, not listed."""
    try:
        jobs = task_jobs(cfg)
    except Exception:
        # A value the listing reads is bad (task=terrain with terrain.sigmas=[]): name it.
        check_sections(cfg, known_keys())
        raise
    sections: set[str] = set()
    seen: set[str] = set()
    todo = list(dict.fromkeys(name for name, _ in jobs))
    while todo:
        name = todo.pop(0)
        if name in seen:
            continue
        seen.add(name)
        st = STAGES[name]
        new = {key.split(".")[0] for key in st.reads} - sections
        check_sections(cfg, new)
        sections |= new
        todo += [n for n, _ in st.inputs(cfg).values()]
    return sections


def derived_configs(cfg: dict) -> list[dict]:
    """Every config the task will run a stage under (other slopes, grid presets of the experiment,
    the figures' grids, the sweep's distance grids, and ``cfg`` itself where it runs one)."""
    return [c for _, c in plan(cfg)]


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
    grid presets) is valid too, in the sections its stores read. :class:`~pipeline.config.ConfigError`
    (one line) otherwise."""
    if cfg["figures"]["only"]:
        _check_figure_names(cfg["figures"]["only"])
    if cfg["task"] == "design":
        check_sections(cfg, {"design"})
    sections = read_sections(cfg)
    seen = set()
    for c in derived_configs(cfg):
        tag = (c["gamma"], repr(c["grid"]))
        if tag in seen:
            continue
        seen.add(tag)
        try:
            validate(c, preflight=False, sections=sections)
        except ConfigError as exc:
            where = f"gamma={c['gamma']:g} on a {c['grid']['shape']} grid"
            raise ConfigError(f"{exc} [in this task's job for {where}]") from None


# Keys that steer a run rather than what a store holds: never "unused".
RUN_KEYS = ("task", "stages", "output", "dask", "figures", "experiment", "hydra", "design")
# Keys every store reads (its key holds the model: pipeline.engine.keys.stage_config): never "unused".
EVERY_STORE_READS = ("model",)


def _value(cfg: dict, dotted: str):
    for part in dotted.split("."):
        if not isinstance(cfg, dict) or part not in cfg:
            return KeyError
        cfg = cfg[part]
    return cfg


def unused_overrides(cfg: dict, overrides, jobs) -> list[str]:
    """The command-line ``overrides`` that no store of the run reads with the value given: the
    stores a task makes under configs of its own (the sweep's slopes, a figure's grid preset) do not
    read the user's ``gamma`` or ``grid``. ``jobs``: ``(stage, config)`` of the stores
    (:func:`plan`, or a runner's ``jobs``)."""
    out = []
    for o in overrides:
        key, eq, _ = o.lstrip("+").partition("=")
        if not eq or o.startswith("~") or key.split(".")[0] in RUN_KEYS + EVERY_STORE_READS:
            continue
        mine = _value(cfg, key)

        def reads(stage, key=key):
            return any(
                key == r or key.startswith(r + ".") or r.startswith(key + ".") for r in STAGES[stage].reads
            )

        def as_given(stage, c, key=key, mine=mine):
            # a group (terrain=smoke) is read as given when a key of it the store reads is as given
            if _value(c, key) == mine:
                return True
            under = [r for r in STAGES[stage].reads if r.startswith(key + ".")]
            return isinstance(mine, dict) and any(_value(c, r) == _value(cfg, r) for r in under)

        if not any(reads(stage) and as_given(stage, c) for stage, c in jobs):
            out.append(o)
    return out
