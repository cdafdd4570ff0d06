"""What the CLI says about a task: before it runs, the overrides none of its stores reads; after, its
stores (each with its grid) and what the crisis sweep found."""

from __future__ import annotations

from ..config import model_of
from ..config.grids import grid_label, terrain_grid
from ..stages import STAGES
from ..store import normalize_root, read_attrs
from .plan import plan, unused_overrides

__all__ = ["store_label", "unused_line", "run_summary"]

# The quick form of each task whose own defaults take minutes whatever grid is given.
QUICK = {"crisis": "+experiment=smoke task=crisis"}


def _reads(stage: str, section: str) -> bool:
    """Whether ``stage``'s store depends on ``section`` under its own config (its ``needs`` included)."""
    st = STAGES[stage]
    if any(r == section or r.startswith(section + ".") for r in st.reads):
        return True
    return any(_reads(n, section) for n in st.needs)


def store_label(stage: str, cfg: dict) -> str:
    """The grid a store is made on, in a few words (:func:`~pipeline.config.grids.grid_label`):
    ``"section 32x32"``; the heelstrike grid of ``preimage``, the map's grid of ``terrain_map``, the
    slopes of the sweep; ``""`` for a store of one slope and no grid (attractor, manifolds, ...)."""
    st = STAGES[stage]
    if "terrain.map_shape" in st.reads:
        return grid_label(terrain_grid(cfg))
    if _reads(stage, "grid"):
        return grid_label(cfg["grid"])
    if _reads(stage, "preimage"):
        rows, cols = cfg["preimage"]["shape"]
        return f"heelstrike {rows}x{cols}"
    if not st.per_gamma:
        s = cfg["sweep"]
        return f"{s['n_gamma']} slopes in [{s['gamma'][0]:g}, {s['gamma'][1]:g}]"
    return ""


def unused_line(cfg: dict, overrides) -> str | None:
    """The line naming the command-line ``overrides`` no store of the task will read (with the
    quick form of a task that has one), or None when every override is read."""
    unused = unused_overrides(cfg, overrides, plan(cfg))
    if not unused:
        return None
    line = f"not used by task={cfg['task']}: {' '.join(unused)} (no store this task makes reads them)"
    if cfg["task"] in QUICK and not cfg["experiment"]["name"]:
        line += f"; the quick form of this task: {QUICK[cfg['task']]}"
    return line


def run_summary(cfg: dict, runner) -> tuple[list[str], list[str], str | None]:
    """``(stores, findings, error)`` after a run: the lines of the stores (stage, status, grid, path);
    for a task with the sweep, the lines of the period doublings and of gamma_c with its bracket;
    ``error``: the line for a gamma_c not found (the CLI exits with 1), else None."""
    results = runner.results
    counts = {s: sum(r.status == s for r in results) for s in ("computed", "resumed", "cached")}
    root = normalize_root(cfg["output"]["root"]) + "/store"
    stores = [
        f"results: {root} ({counts['computed']} computed, {counts['resumed']} resumed, "
        f"{counts['cached']} cached; model {model_of(cfg).label()})"
    ]
    labels = {r.path: store_label(r.stage, runner.configs[r.path]) for r in results}
    width = max([len(v) for v in labels.values()] + [0])
    stores += [f"  {r.stage:<10} {r.status:<8} {labels[r.path]:<{width}} {r.path}" for r in results]
    sweep = [r for r in results if r.stage == "sweep"]
    if not sweep:
        return stores, [], None
    a = read_attrs(sweep[-1].path) or {}
    doublings = ", ".join(f"{g:.6g}" for g in a.get("period_doublings", [])) or "none located"
    findings = [f"period doublings at gamma = {doublings}"]
    if a.get("crisis_error"):
        return stores, findings, f"crisis error: gamma_c not found: {a['crisis_error']}"
    lo, hi = a["gamma_c_lo"], a["gamma_c_hi"]
    findings.append(
        f"boundary crisis: gamma_c = {a['gamma_c']:.8g} in [{lo:.8g}, {hi:.8g}] ({a['crisis_criterion']})"
    )
    return stores, findings, None
