"""task=design: the controlled walker's parameters that maximize an objective at one slope.

The box is ``design.hip_stiffness``, ``design.push_off``, ``design.push_off_gain`` (a number pins a
parameter, ``[lo, hi]`` searches it). The objective (``design.objective``):

- ``basin_share``: the share of the grid window's points in B (the ``steps`` store on ``grid``), with
  the resolution error half the share of B's points on its boundary (a grid neighbour outside B: at
  the grid's resolution those could go either way);
- ``lifetime``: the mean steps to fall from the attractor on rough terrain at slope spread
  ``design.sigma`` (the ``terrain`` store's Monte Carlo mean and its standard error).

**Search.** A coarse lattice of ``design.coarse`` points per searched parameter, then ``design.refine``
iterations of a compass (pattern) search from the best point: try one lattice step up and down along
each searched parameter, move to the best improvement, else halve the step. Why not scipy.optimize:
both objectives are piecewise constant in the parameters at a fixed grid or sample (a share of grid
points, a Monte Carlo mean with common random numbers), where gradients are zero or noise and
Nelder-Mead's simplex collapses on plateaus; a compass search needs only comparisons and converges
on such functions to a point no lattice step improves (Kolda, Lewis, Torczon, SIAM Review 45, 2003).
Its points lie on dyadic refinements of the coarse lattice, written as exact fractions of the box, so
every evaluation is a cached store under its own config: a rerun, a longer refinement or a widened
box that keeps the lattice reuses every store already made.

Writes ``design_table.csv`` / ``.md`` (every evaluation), the figures (:mod:`pipeline.figures.design`)
and prints the best parameters, the objective with its error and the passive baseline.
"""

from __future__ import annotations

import copy
import csv
import logging
import math
import os
from fractions import Fraction

import numpy as np

from ..config import model_of
from ..engine import Runner
from ..store import open_dataset

__all__ = ["AXES", "design_axes", "lattice_value", "design_jobs", "design"]

log = logging.getLogger("pipeline")

AXES = ("hip_stiffness", "push_off", "push_off_gain")


def design_axes(cfg: dict) -> dict:
    """``{parameter: (lo, hi)}`` of the design box (``lo == hi``: pinned)."""
    out = {}
    for name in AXES:
        v = cfg["design"][name]
        lo, hi = (v[0], v[1]) if isinstance(v, (list, tuple)) else (v, v)
        out[name] = (float(lo), float(hi))
    return out


def lattice_value(lo: float, hi: float, t: Fraction) -> float:
    """The point at the exact fraction ``t`` of ``[lo, hi]``: the same float for the same fraction in
    every run (store configs, hence keys, repeat)."""
    return float(Fraction(lo) + (Fraction(hi) - Fraction(lo)) * t)


def _with_model(cfg: dict, params: dict) -> dict:
    out = copy.deepcopy(cfg)
    out["model"] = {"name": "controlled", **{k: float(v) for k, v in params.items()}}
    return out


def _passive(cfg: dict) -> dict:
    out = copy.deepcopy(cfg)
    out["model"] = {"name": "simplest"}
    return out


def design_jobs(cfg: dict) -> list[tuple[str, dict]]:
    """``(stage, config)`` of the coarse lattice's evaluations and the passive baseline (the
    refinement's points depend on the values found: they are not known before)."""
    axes = design_axes(cfg)
    obj = _Objective(None, cfg)
    stage = "steps" if obj.kind == "basin_share" else "terrain"
    free = [k for k, (lo, hi) in axes.items() if hi > lo]
    n = max(int(cfg["design"]["coarse"]) - 1, 1)
    out = []
    for idx in np.ndindex(*[n + 1] * len(free)) if free else [()]:
        params = {k: lo for k, (lo, hi) in axes.items()}
        for k, i in zip(free, idx, strict=True):
            params[k] = lattice_value(*axes[k], Fraction(i, n))
        out.append((stage, obj._config(_with_model(cfg, params))))
    if float(cfg["gamma"]) > 0:
        out.append((stage, obj._config(_passive(cfg))))
    return out


class _Objective:
    """The objective of a point of the box, each evaluation a store ensured through the runner."""

    def __init__(self, runner: Runner, cfg: dict):
        self.runner, self.cfg = runner, cfg
        self.kind = cfg["design"]["objective"]
        self.sigma = float(cfg["design"].get("sigma") or cfg["terrain"]["map_sigma"])
        self.rows = []

    def _config(self, c: dict) -> dict:
        if self.kind == "lifetime":
            c = copy.deepcopy(c)
            c["terrain"]["sigmas"] = [self.sigma]
        return c

    def store(self, c: dict):
        """``(value, error, path)`` of the objective under config ``c`` (NaN where the walker has no
        gait to measure from: a lifetime without an attractor)."""
        c = self._config(c)
        if self.kind == "basin_share":
            res = self.runner.ensure("steps", c)
            from walker.metrics import share_error

            inb = np.asarray(open_dataset(res.path)["in_basin"].values, dtype=bool)
            return float(inb.mean()), share_error(inb), res.path
        try:
            res = self.runner.ensure("terrain", c)
        except ValueError as exc:  # no attractor for this design: nothing to walk from
            log.info("design: %s", exc)
            return math.nan, math.nan, ""
        ds = open_dataset(res.path)
        return float(ds["mc_mean"].values[0]), float(ds["mc_sem"].values[0]), res.path

    def __call__(self, params: dict) -> float:
        value, error, path = self.store(_with_model(self.cfg, params))
        self.rows.append({**params, "objective": value, "error": error, "store": path})
        return value


def _search(obj: _Objective, axes: dict, coarse: int, refine: int) -> tuple[dict, float]:
    free = [k for k, (lo, hi) in axes.items() if hi > lo]
    pinned = {k: lo for k, (lo, hi) in axes.items() if hi == lo}
    seen: dict[tuple, float] = {}

    def value(t: dict) -> float:
        key = tuple(t[k] for k in free)
        if key not in seen:
            params = {**pinned, **{k: lattice_value(*axes[k], t[k]) for k in free}}
            v = obj(params)
            seen[key] = -math.inf if math.isnan(v) else v
        return seen[key]

    n = max(coarse - 1, 1)
    grids = [[Fraction(i, n) for i in range(n + 1)] for _ in free] if free else []
    best_t, best = {}, -math.inf
    for idx in np.ndindex(*[len(g) for g in grids]) if free else [()]:
        t = {k: grids[j][i] for j, (k, i) in enumerate(zip(free, idx, strict=True))}
        v = value(t)
        if v > best:
            best_t, best = t, v
    step = Fraction(1, n)
    for _ in range(refine if free else 0):
        moved = False
        cands = []
        for k in free:
            for sgn in (1, -1):
                t = dict(best_t)
                t[k] = best_t[k] + sgn * step
                if 0 <= t[k] <= 1:
                    cands.append(t)
        for t in cands:
            v = value(t)
            if v > best:
                best_t, best, moved = t, v, True
        if not moved:
            step /= 2
    params = {**pinned, **{k: lattice_value(*axes[k], best_t[k]) for k in free}}
    return params, best


def _write_table(rows: list[dict], run_dir: str) -> tuple[str, str]:
    cols = [*AXES, "objective", "error", "store"]
    csv_path = os.path.join(run_dir, "design_table.csv")
    md_path = os.path.join(run_dir, "design_table.md")
    os.makedirs(run_dir, exist_ok=True)
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({c: r.get(c, "") for c in cols})
    with open(md_path, "w") as f:
        f.write("| " + " | ".join(cols[:-1]) + " |\n|" + "---|" * (len(cols) - 1) + "\n")
        for r in rows:
            f.write("| " + " | ".join(f"{r[c]:.6g}" for c in cols[:-1]) + " |\n")
    return csv_path, md_path


def _mechanism(runner: Runner, cfg: dict) -> dict:
    """The stores of the mechanism figure under ``cfg``: B (steps) and T^-1(D) (preimage)."""
    return {
        "steps": open_dataset(runner.ensure("steps", cfg).path),
        "preimage": open_dataset(runner.ensure("preimage", cfg).path),
    }


def design(runner: Runner, cfg: dict, run_dir: str) -> dict:
    """Run the search (module docstring) at ``cfg["gamma"]``; returns the summary record (best
    parameters, objective and error, the passive baseline, the table's paths and the figures)."""
    import walker

    axes = design_axes(cfg)
    obj = _Objective(runner, cfg)
    best, best_value = _search(obj, axes, int(cfg["design"]["coarse"]), int(cfg["design"]["refine"]))
    row = next(r for r in obj.rows if all(r[k] == v for k, v in best.items()))
    gamma = float(cfg["gamma"])
    base_cfg = _passive(cfg) if gamma > 0 else _with_model(cfg, dict.fromkeys(AXES, 0.0))
    try:
        base_value, base_err, _ = obj.store(base_cfg)
    except ValueError as exc:
        log.info("design: passive baseline: %s", exc)
        base_value, base_err = math.nan, math.nan
    csv_path, md_path = _write_table(obj.rows, run_dir)
    best_model = model_of(_with_model(cfg, best))
    summary = {
        "gamma": gamma,
        "objective": obj.kind,
        "sigma": obj.sigma if obj.kind == "lifetime" else None,
        "best": best,
        "best_label": best_model.label(),
        "value": best_value,
        "error": row["error"],
        "passive": base_value,
        "passive_error": base_err,
        "evaluations": len(obj.rows),
        "table": [csv_path, md_path],
    }
    from ..figures.design import design_figures

    mech = None
    if gamma > 0:
        mech = {"passive": _mechanism(runner, base_cfg), "best": _mechanism(runner, _with_model(cfg, best))}
        th = np.linspace(0.0, 0.6, 400)
        thm = np.linspace(-0.6, 0.0, 400)
        mech["curves"] = {
            "wcs": (th, walker.wcs(th, gamma)),
            "wcu": (thm, walker.wcu(thm, gamma)),
        }
    summary["figures"] = [
        str(p) for p in design_figures(obj.rows, axes, summary, mech, os.path.join(run_dir, "figures"))
    ]
    log.info(
        "design at gamma=%g: best %s, %s = %.4g +- %.2g (passive: %.4g +- %.2g), %d evaluations",
        gamma,
        best_model.label(),
        obj.kind,
        best_value,
        row["error"],
        base_value,
        base_err,
        len(obj.rows),
    )
    print(
        f"design gamma={gamma:g}: best {best_model.label()}: {obj.kind} = {best_value:.4g} +- "
        f"{row['error']:.2g}; passive baseline {base_value:.4g} +- {base_err:.2g}; "
        f"{len(obj.rows)} evaluations; table {csv_path}"
    )
    return summary
