"""``python -m pipeline --help``: the tasks, the config groups and the keys set most, each key with
its default and its ``doc`` from the schema; the whole config is ``--cfg job`` away."""

from __future__ import annotations

from .presets import CONF_DIR, known_presets
from .schema import TASKS
from .validate import schema_fields

__all__ = ["TASK_HELP", "COMMON_KEYS", "help_text"]

TASK_HELP = {
    "basin": "every data stage for gamma on grid (stages=[...] picks some)",
    "crisis": "the sweep over gamma: period doublings, the boundary crisis gamma_c",
    "figures": "the stores the paper's figures need, then the figures and report.html",
    "paper": "basin for the experiment's slopes and grids, then crisis, then figures",
    "metrics-table": "the metrics store of every slope, then metrics_table.csv / .md",
    "terrain": "rough terrain: lifetimes over terrain.sigmas, the map, its figures",
    "design": "the controlled walker's parameters (design.*) that maximize design.objective",
    "robustness": "outcome map, Wada test, fatal perturbation and push, GSN, basin stability",
}

# The keys people set most; every key is in docs/configuration.md and in --cfg job.
COMMON_KEYS = (
    "gamma",
    "stages",
    "grid.shape",
    "grid.chunk",
    "grid.refine",
    "steps.n_max",
    "output.root",
    "dask.address",
    "dask.num_workers",
    "experiment.gammas",
    "figures.only",
    "terrain.sigmas",
)

QUICK_FORMS = (
    ("grid=smoke", "every data stage on 32 x 32: seconds"),
    ("+experiment=smoke task=crisis", "the crisis sweep on a few slopes: a minute or two"),
    ("+experiment=smoke", "every figure of the paper on tiny grids"),
    ("task=terrain terrain=smoke grid=smoke", "rough terrain in seconds"),
    ("task=robustness grid=smoke terrain=smoke", "every robustness measure in seconds"),
    ("model=controlled model.hip_stiffness=0.5 grid=smoke", "the controlled walker (hip spring k=0.5)"),
    ("gamma=0.016,0.019 --multirun", "one job per slope, sharing the cache"),
)


def _defaults_of_groups() -> dict:
    """``{group: preset}`` of conf/config.yaml's defaults list."""
    from omegaconf import OmegaConf

    out = {}
    for entry in OmegaConf.load(CONF_DIR / "config.yaml").get("defaults", []):
        if isinstance(entry, dict) or OmegaConf.is_dict(entry):
            out.update({str(k): str(v) for k, v in dict(entry).items()})
    return out


def help_text(defaults: dict) -> str:
    """The help page; ``defaults``: the composed plain config without overrides (its values are
    the defaults shown)."""
    groups = _defaults_of_groups()
    lines = [
        "walkbasin: the basin of attraction of passive dynamic walking (Obayashi et al.), stage by stage.",
        "",
        "python -m pipeline [key=value ...] [--multirun]",
        "",
        "task=" + " | ".join(f"{t} (default)" if t == defaults["task"] else t for t in TASKS),
    ]
    width = max(len(t) for t in TASKS)
    lines += [f"  {t:<{width}}  {TASK_HELP[t]}" for t in TASKS]
    lines += ["", "Config groups (group=NAME; experiment has no default: +experiment=NAME):"]
    for group in sorted(p.name for p in CONF_DIR.iterdir() if p.is_dir()):
        mark = f"  (default: {groups[group]})" if group in groups else ""
        lines.append(f"  {group}: {', '.join(known_presets(group))}{mark}")
    lines += ["", "Keys set most (key=value; every key: docs/configuration.md):"]
    docs = {dotted: f.metadata.get("doc", "") for dotted, f, _ in schema_fields()}
    width = max(len(k) for k in COMMON_KEYS)
    lines += [f"  {k:<{width}}  {docs[k]}; default {_value(defaults, k)}" for k in COMMON_KEYS]
    lines += ["", "Quick forms:"]
    width = max(len(q) for q, _ in QUICK_FORMS)
    lines += [f"  python -m pipeline {q:<{width}}  # {what}" for q, what in QUICK_FORMS]
    lines += [
        "",
        "--cfg job prints the whole config (with the overrides given) without running; --version the",
        "versions to quote with a result; --hydra-help Hydra's own options.",
    ]
    return "\n".join(lines)


def _value(cfg: dict, dotted: str) -> str:
    for part in dotted.split("."):
        cfg = cfg[part]
    if isinstance(cfg, bool):
        return str(cfg).lower()
    if isinstance(cfg, list):
        return "[" + ",".join(str(v) for v in cfg) + "]"
    return str(cfg) if cfg != "" else "''"
