"""task=robustness: for each slope (``gamma``, or each of ``experiment.gammas``) the steps store of
``grid``, the robustness store (pipeline.stages.robustness) and the rough-terrain store at the one
spread ``robustness.sigma`` (the terrain stage with ``terrain.sigmas=[robustness.sigma]``); then the
robustness figures and the report (one row per slope of the run's model: every quantifier with its
error, each read from the store it names)."""

from __future__ import annotations

import copy

from ..config import with_overrides
from ..engine import Runner
from ..figures import Need, Number
from .basin import gammas
from .figures import draw_specs, need_jobs

__all__ = ["robustness_config", "robustness_jobs", "robustness_plan", "robustness", "robustness_numbers"]


def robustness_config(cfg: dict) -> dict:
    """``cfg`` with ``terrain.sigmas = [robustness.sigma]``: the terrain store this task reads."""
    out = copy.deepcopy(cfg)
    out["terrain"]["sigmas"] = [float(cfg["robustness"]["sigma"])]
    return out


def robustness_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store of task=robustness (``cfg``: :func:`robustness_config`'s)."""
    out = []
    for g in gammas(cfg):
        c = with_overrides(cfg, g)
        out += [("steps", c), ("robustness", c), ("terrain", c)]
    return out


def robustness_numbers(gamma: float, cfg: dict) -> dict:
    """``{key: Number}`` of one slope's row of the report."""
    r = cfg["robustness"]
    rob, ter = Need("robustness", gamma), Need("terrain", gamma)
    no_err = "no error estimate"
    out = {
        "measured from": Number("point the perturbations start from", rob, "attr:point_source", fmt="s"),
        "period": Number("period of that gait (0: chaotic)", rob, "attr:period", "1", fmt="d"),
    }
    for name, long in (
        ("walks", "keeps walking"),
        ("forward", "falls forward"),
        ("backward", "falls backward"),
    ):
        out[f"share {name}"] = Number(
            f"share of the window's starts that {long}",
            rob,
            f"var:share_{name}",
            "1",
            error=f"var:share_{name}_err",
            note="error: half the share of its points on its boundary (grid resolution)",
        )
    out["S_b"] = Number("basin entropy (3 outcomes)", rob, "var:S_b", "nat", no_error=no_err)
    out["S_bb"] = Number("boundary basin entropy (3 outcomes)", rob, "var:S_bb", "nat", no_error=no_err)
    for q in range(r["wada_q"] + 1):
        out[f"W_3(q={q})"] = Number(
            f"share of boundary boxes seeing all 3 outcomes after {q} refinements",
            rob,
            f"item:wada_W_all:{q}",
            "1",
            no_error=no_err,
        )
    out["Wada"] = Number("Wada verdict: 1 when W_3(q_max) >= threshold", rob, "var:wada", "1", fmt=".0f")
    out["n_boundary"] = Number("boundary boxes of the Wada test", rob, "var:wada_n_boundary", "1", fmt=".0f")
    for key, how, label in (
        ("MFP", "var:mfp_radius", "minimal fatal perturbation (worst point)"),
        ("MFP mean", "var:mfp_mean_radius", "minimal fatal perturbation (mean over the points)"),
    ):
        out[key] = Number(label, rob, how, "rad", error="var:mfp_resolution", note="error: bracket width")
    for k, ph in enumerate(r["phases"]):
        for side in ("forward", "backward"):
            out[f"push {side}, phase={ph:g}"] = Number(
                f"smallest fatal {side} push at phase {ph:g} of the step",
                rob,
                f"item:push_{side}:{k}",
                "rad / sqrt(l/g)",
                error="var:push_resolution",
                note="error: bracket width",
            )
    out["GSN"] = Number(
        "gait sensitivity norm",
        rob,
        "var:gsn",
        "1",
        error="var:gsn_err",
        note="error: |linearized - simulated|",
        missing="no stable periodic gait",
    )
    for k, rad in enumerate(r["lbs_radii"]):
        out[f"LBS, r={rad:g}"] = Number(
            f"local basin stability at radius {rad:g}",
            rob,
            f"item:lbs_probability:{k}",
            "1",
            error=f"item:lbs_error:{k}",
            note="error: Monte Carlo standard error",
        )
    s = r["sigma"]
    out[f"MC, sigma={s:g}"] = Number(
        f"mean steps to fall at sigma = {s:g} (Monte Carlo)",
        ter,
        "item:mc_mean:0",
        "steps",
        error="item:mc_sem:0",
    )
    out[f"chain, sigma={s:g}"] = Number(
        f"mean steps to fall at sigma = {s:g} (Markov chain)",
        ter,
        "item:chain_mean:0",
        "steps",
        error="item:chain_error:0",
    )
    return out


def _selection(cfg: dict) -> tuple[list, dict, dict]:
    """``(specs, per_gamma, crisis)`` of task=robustness: its figures and each slope's report row."""
    from ..figures.robustness import robustness_specs

    gs = gammas(cfg)
    specs = robustness_specs(gs, cfg["robustness"]["sigma"])
    return specs, {f"{g:g}": robustness_numbers(g, cfg) for g in gs}, {}


def robustness_plan(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of every store task=robustness ensures or opens, in order."""
    cfg = robustness_config(cfg)
    return robustness_jobs(cfg) + need_jobs(cfg, *_selection(cfg))


def robustness(runner: Runner, cfg: dict, run_dir: str) -> list[dict]:
    cfg = robustness_config(cfg)
    for stage, c in robustness_jobs(cfg):
        runner.ensure(stage, c)
    specs, per_gamma, crisis = _selection(cfg)
    return draw_specs(runner, cfg, specs, run_dir, per_gamma, crisis)
