"""terrain: steps to fall on rough terrain from the attractor, at each slope spread sigma -- Monte
Carlo (mean, standard error, survival curve) and the Markov chain (mean with its error estimate and
whether it converged, lambda2, quasi-stationary distribution) side by side (walker.terrain;
docs/terrain.md has the model and what is counted).

Wiring over :func:`walker.attractor_lifetime` and :func:`walker.terrain_chain`, both started from
the attractor store's attractor (its periodic orbit's points, or its samples when chaotic).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..config import integrator_settings, model_of
from .base import Stage, pad_rows, var

__all__ = ["STAGE", "build", "attractor_of"]

READS = ("gamma", "integrator")
READS += tuple(f"terrain.{k}" for k in ("sigmas", "walkers", "n_max", "rounds", "seed"))
READS += tuple(f"terrain.chain_{k}" for k in ("cells", "samples", "slopes"))


def attractor_of(ds):
    """The attractor store as walker.terrain takes an attractor: ``fell``, ``orbit.points`` (a stable
    periodic orbit, else None) and ``points`` (its samples)."""
    a = ds.attrs
    periodic = int(a.get("period", 0)) > 0 and bool(a.get("stable"))
    orbit = (
        SimpleNamespace(points=np.column_stack([a["orbit_theta1"], a["orbit_dtheta1"]])) if periodic else None
    )
    pts = np.column_stack([ds["theta1"].values, ds["dtheta1"].values])
    return SimpleNamespace(
        fell=bool(a.get("fell", True)), orbit=orbit, points=pts[np.all(np.isfinite(pts), axis=1)]
    )


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker import attractor_lifetime, terrain_chain

    t, gamma = cfg["terrain"], cfg["gamma"]
    att = attractor_of(inputs["attractor"])
    settings, model = integrator_settings(cfg["integrator"]), model_of(cfg)
    mc, ch = [], []
    for sigma in t["sigmas"]:
        kw = {"attractor": att, "seed": t["seed"], "settings": settings, "model": model}
        mc.append(
            attractor_lifetime(gamma, sigma, t["walkers"], n_max=t["n_max"], max_rounds=t["rounds"], **kw)
        )
        ch.append(terrain_chain(gamma, sigma, t["chain_cells"], t["chain_samples"], t["chain_slopes"], **kw))
    n_surv, n_qsd = max(r.survival.n.size for r in mc), max(c.n_states for c in ch)
    qsd_xy = [c.chain.grid.samples(c.chain.keys, 1) for c in ch]  # cell centres, (theta1, theta1')
    steps_u, rad = "steps", "rad"

    data = {
        "mc_mean": var(
            "sigma", [r.mean for r in mc], steps_u, "mean steps to fall from the attractor (Monte Carlo)"
        ),
        "mc_sem": var("sigma", [r.sem for r in mc], steps_u, "standard error of mc_mean"),
        "mc_censored": var("sigma", [r.n_censored for r in mc], "1", "walkers still walking at the cap"),
        "start_mean": var(
            ("sigma", "start"),
            pad_rows([r.start_mean for r in mc], mc[0].starts.shape[0]),
            steps_u,
            "mean steps to fall from each start",
        ),
        "survival": var(
            ("sigma", "n"), pad_rows([r.survival.p for r in mc], n_surv), "1", "P(steps >= n) (Monte Carlo)"
        ),
        "survival_lower": var(
            ("sigma", "n"),
            pad_rows([r.survival.lower for r in mc], n_surv),
            "1",
            "lower end of its 95 % Wilson interval",
        ),
        "survival_upper": var(
            ("sigma", "n"),
            pad_rows([r.survival.upper for r in mc], n_surv),
            "1",
            "upper end of its 95 % Wilson interval",
        ),
        "chain_mean": var(
            "sigma",
            [float(np.mean(c.mean_point)) for c in ch],
            steps_u,
            "mean steps to fall from the starts (Markov chain)",
        ),
        "chain_error": var(
            "sigma",
            [c.error for c in ch],
            steps_u,
            "error estimate of chain_mean from the chain at 1/4, 1/2 and all the cells (walker.terrain)",
        ),
        "chain_converged": var(
            "sigma",
            np.array([c.converged for c in ch]),
            "1",
            "chain_error <= chain_tol chain_mean with an observed order >= 1",
        ),
        "chain_cells_needed": var(
            "sigma",
            [c.cells_needed for c in ch],
            "1",
            "cells per axis at which chain_error would reach chain_tol chain_mean (predicted)",
        ),
        "chain_lambda2": var(
            "sigma", [c.lambda2 for c in ch], "1", "second eigenvalue of the chain (Perron root of Q)"
        ),
        "chain_relaxation": var("sigma", [c.relaxation for c in ch], steps_u, "1 / (1 - lambda2)"),
        "chain_p_escape": var(
            "sigma",
            [float(np.max(c.p_escape)) for c in ch],
            "1",
            "largest probability of leaving the chain's box",
        ),
        "chain_states": var("sigma", [c.n_states for c in ch], "1", "cells the chain kept"),
        "qsd": var(
            ("sigma", "state"),
            pad_rows([c.solution.qsd for c in ch], n_qsd),
            "1",
            "quasi-stationary distribution over the cells",
        ),
        "qsd_theta1": var(
            ("sigma", "state"), pad_rows([xy[:, 0] for xy in qsd_xy], n_qsd), rad, "theta1 of the cell centre"
        ),
        "qsd_dtheta1": var(
            ("sigma", "state"),
            pad_rows([xy[:, 1] for xy in qsd_xy], n_qsd),
            "rad / sqrt(l/g)",
            "theta1' of the cell centre",
        ),
        "qsd_cell_area": var(
            "sigma",
            [float(np.prod(c.chain.grid.cell_size)) for c in ch],
            "rad^2 / sqrt(l/g)",
            "area of a chain cell",
        ),
    }
    coords = {
        "sigma": var(
            "sigma", np.asarray(t["sigmas"], dtype=float), rad, "standard deviation of the per-step slope"
        ),
        "n": var("n", np.arange(n_surv), steps_u, "steps taken"),
        "start_theta1": var("start", mc[0].starts[:, 0], rad, "theta1 of the start"),
        "start_dtheta1": var("start", mc[0].starts[:, 1], "rad / sqrt(l/g)", "theta1' of the start"),
    }
    attrs = {
        "model": "step k on a slope N(gamma, sigma^2) truncated to (0, 0.1) by redrawing; the state carried "
        "unchanged, x_{k+1} = S(x_k; gamma_k); any fall ends the walk; steps = successful strides",
        "walkers": int(t["walkers"]),
        "n_cap": int(mc[0].n_cap),
        "seed": int(t["seed"]),
        "chain_cells": int(t["chain_cells"]),
        "chain_samples": int(t["chain_samples"]),
        "chain_slopes": int(t["chain_slopes"]),
        "chain_tol": float(ch[0].tol),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


STAGE = Stage(name="terrain", module_file=__file__, reads=READS, needs=("attractor",), build=build)
