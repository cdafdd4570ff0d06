"""sweep (task=crisis): attractors over gamma, the period-doubling cascade, the boundary crisis gamma_c,
transient lifetimes beyond it and their power law, and the attractor's distance to the complement of B.

Wiring over :func:`walker.crisis_sweep` and, at every ``sweep.distance_every``-th slope and at
``sweep.distance_gammas``, :func:`walker.metrics.measure_contact` of the closest approach as the
contact stage reads and calls it (on the steps and attractor stores of ``sweep.distance_grid``
there).
"""

from __future__ import annotations

import numpy as np

from ..config import integrator_settings, model_of, with_overrides
from .base import Stage, var
from .contact import CONTACT_RULE, measure

__all__ = ["STAGE", "build", "summary", "sweep_gammas", "distance_indices", "distance_gammas", "extra_inputs"]


def sweep_gammas(s: dict) -> np.ndarray:
    """The slopes of the sweep (rad)."""
    return np.linspace(s["gamma"][0], s["gamma"][1], s["n_gamma"])


def distance_indices(s: dict) -> list[int]:
    """Indices of the sweep slopes at which the distance to the complement of B is measured."""
    return list(range(0, s["n_gamma"], s["distance_every"])) if s["distance_every"] else []


def distance_gammas(s: dict) -> np.ndarray:
    """The slopes of the distance measurements: every ``distance_every``-th sweep slope and
    ``distance_gammas`` (sorted, without repeats)."""
    g = sweep_gammas(s)
    return np.unique(np.concatenate([g[distance_indices(s)], np.asarray(s["distance_gammas"], dtype=float)]))


def extra_inputs(cfg: dict) -> dict:
    """A steps store (grid ``sweep.distance_grid``) and an attractor store at every distance slope."""
    s = cfg["sweep"]
    out = {}
    for i, g in enumerate(distance_gammas(s)):
        c = with_overrides(cfg, float(g), s["distance_grid"])
        out[f"steps_{i}"], out[f"attractor_{i}"] = ("steps", c), ("attractor", c)
    return out


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker import crisis_sweep

    s = cfg["sweep"]
    gam = sweep_gammas(s)
    keys = ("n_transient", "n_samples", "n_doublings", "gamma_ref", "crisis_bracket", "crisis_tol")
    keys += ("crisis_steps", "crisis_seeds", "lifetime_offsets", "n_lifetimes", "lifetime_n_max")
    r = crisis_sweep(
        gam, **{k: s[k] for k in keys}, settings=integrator_settings(cfg["integrator"]), model=model_of(cfg)
    )
    sw, cascade, fit = r.sweep, r.cascade, r.fit
    dg = distance_gammas(s)
    dist, lower, grid_dist = (np.full(dg.size, np.nan) for _ in range(3))
    for i, g in enumerate(dg):
        att = inputs[f"attractor_{i}"]
        if bool(att.attrs.get("fell", True)):
            continue
        pts = np.column_stack([att["theta1"].values, att["dtheta1"].values])
        near, c = measure(inputs[f"steps_{i}"], pts, float(g), cfg["contact"], model_of(cfg))
        dist[i], lower[i], grid_dist[i] = c.distance, c.lower, float(near.distance.min())

    nan = float("nan")
    data = {
        "theta1": var(("gamma", "sample"), sw.points[..., 0], "rad", "attractor theta1"),
        "dtheta1": var(("gamma", "sample"), sw.points[..., 1], "rad / sqrt(l/g)", "attractor theta1'"),
        "period": var("gamma", sw.period, "1", "period (0 = not periodic)"),
        "lyapunov": var("gamma", sw.lyapunov, "1 / step", "largest Lyapunov exponent"),
        "fell": var("gamma", sw.fell, "1", "no attractor found (the walker fell)"),
        "multiplier_abs": var(
            ("gamma", "k"), np.abs(np.asarray(sw.multipliers)), "1", "|multipliers| of the periodic orbit"
        ),
        "boundary_distance": var(
            "gamma_d", dist, "rad", "closest approach of the attractor to the complement of B"
        ),
        "boundary_distance_lower": var("gamma_d", lower, "rad", "lower end of boundary_distance's error bar"),
        "boundary_distance_grid": var("gamma_d", grid_dist, "rad", "the distance grid's own estimate"),
        "lifetime": var("gamma_above", r.lifetime, "steps", "mean steps before falling"),
        "lifetime_err": var("gamma_above", r.lifetime_err, "steps", "standard error of the mean"),
    }
    coords = {
        "gamma": var("gamma", gam, "rad", "slope gamma"),
        "gamma_above": var("gamma_above", r.gamma_above, "rad", "slope beyond the crisis"),
        "gamma_d": var("gamma_d", dg, "rad", "slopes of the distance measurements"),
    }
    attrs = {
        "period_doublings": [] if cascade is None else [float(g) for g in cascade.gammas],
        "feigenbaum_ratios": [] if cascade is None else [float(x) for x in cascade.ratios],
        "gamma_c": r.gamma_c,
        "gamma_c_lo": r.gamma_c_lo,
        "gamma_c_hi": r.gamma_c_hi,
        "crisis_error": r.crisis_error,
        "crisis_criterion": r.criterion,
        "lifetime_exponent": float(fit.alpha) if fit else nan,
        "lifetime_exponent_err": float(fit.alpha_err) if fit else nan,
        "lifetime_prefactor": float(np.exp(fit.log_prefactor)) if fit else nan,
        "distance_rule": CONTACT_RULE,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


SUMMARY_KEYS = (
    "period_doublings",
    "feigenbaum_ratios",
    "gamma_c",
    "gamma_c_lo",
    "gamma_c_hi",
    "crisis_error",
)
SUMMARY_KEYS += ("lifetime_exponent", "lifetime_exponent_err", "lifetime_prefactor")


def summary(ds) -> dict:
    """The small JSON summary written next to the sweep store."""
    return {k: ds.attrs[k] for k in SUMMARY_KEYS}


STAGE = Stage(
    name="sweep",
    module_file=__file__,
    reads=("sweep", "integrator", "contact"),
    per_gamma=False,
    build=build,
    extra_inputs=extra_inputs,
    summary=summary,
)
