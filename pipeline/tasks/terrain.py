"""task=terrain: for each slope (``gamma``, or each of ``experiment.gammas``) the rough-terrain store
(Monte Carlo and Markov chain over ``terrain.sigmas``), its map over the window and the steps store
of the map's grid; then the terrain figures and the report (its rows: each sigma's numbers)."""

from __future__ import annotations

from ..config import with_overrides, with_terrain_grid
from ..engine import Runner
from ..figures import Need, Number, terrain_specs
from .basin import gammas
from .figures import draw_specs, need_jobs

__all__ = ["terrain_jobs", "terrain_plan", "terrain", "terrain_numbers"]


def terrain_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store of task=terrain."""
    out = []
    for g in gammas(cfg):
        c = with_overrides(cfg, g)
        out += [("terrain", c), ("terrain_map", c), ("steps", with_terrain_grid(c))]
    return out


def terrain_numbers(gamma: float, sigmas) -> dict:
    """``{key: Number}`` of one slope's row of the report: at each sigma, the Monte Carlo and chain
    means and the chain's lambda2."""
    need, out = Need("terrain", gamma), {}
    for k, s in enumerate(sigmas):
        out[f"MC, sigma={s:g}"] = Number(
            f"mean steps to fall at sigma = {s:g} (Monte Carlo)",
            need,
            f"item:mc_mean:{k}",
            "steps",
            error=f"item:mc_sem:{k}",
            fmt=".4g",
        )
        out[f"chain, sigma={s:g}"] = Number(
            f"mean steps to fall at sigma = {s:g} (Markov chain)",
            need,
            f"item:chain_mean:{k}",
            "steps",
            error=f"item:chain_error:{k}",
            fmt=".4g",
        )
        out[f"lambda2, sigma={s:g}"] = Number(
            f"second eigenvalue at sigma = {s:g}", need, f"item:chain_lambda2:{k}", "1", fmt=".5f"
        )
    return out


def _selection(cfg: dict) -> tuple[list, dict, dict]:
    """``(specs, per_gamma, crisis)`` of task=terrain: its figures and each slope's report row."""
    t = cfg["terrain"]
    specs = terrain_specs(gammas(cfg), t["sigmas"], t["map_sigma"])
    return specs, {f"{g:g}": terrain_numbers(g, t["sigmas"]) for g in gammas(cfg)}, {}


def terrain_plan(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store task=terrain ensures or opens, in order."""
    return terrain_jobs(cfg) + need_jobs(cfg, *_selection(cfg))


def terrain(runner: Runner, cfg: dict, run_dir: str) -> list[dict]:
    for stage, c in terrain_jobs(cfg):
        runner.ensure(stage, c)
    specs, per_gamma, crisis = _selection(cfg)
    return draw_specs(runner, cfg, specs, run_dir, per_gamma, crisis)
