"""sweep (task=crisis): attractors over gamma, the period-doubling cascade, the boundary crisis gamma_c,
transient lifetimes beyond it and their power law, and the attractor's distance to the complement of B.

Wiring over :func:`walker.crisis_sweep` and :func:`walker.metrics.distance_to_complement` (on the
steps stores of ``sweep.distance_grid`` at every ``sweep.distance_every``-th slope).
"""

from __future__ import annotations

import numpy as np

from ..config import integrator_settings, with_overrides
from .base import Stage

__all__ = ["STAGE", "build", "summary", "sweep_gammas", "distance_indices", "extra_inputs"]


def sweep_gammas(s: dict) -> np.ndarray:
    """The slopes of the sweep (rad)."""
    return np.linspace(s["gamma"][0], s["gamma"][1], s["n_gamma"])


def distance_indices(s: dict) -> list[int]:
    """Indices of the sweep slopes at which the distance to the complement of B is measured."""
    return list(range(0, s["n_gamma"], s["distance_every"])) if s["distance_every"] else []


def extra_inputs(cfg: dict) -> dict:
    """A steps store (grid ``sweep.distance_grid``) at every distance slope of the sweep."""
    s = cfg["sweep"]
    g = sweep_gammas(s)
    return {
        f"steps_{i}": ("steps", with_overrides(cfg, float(g[i]), s["distance_grid"]))
        for i in distance_indices(s)
    }


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker import crisis_sweep
    from walker.metrics import distance_to_complement

    s = cfg["sweep"]
    gam = sweep_gammas(s)
    keys = ("n_transient", "n_samples", "n_doublings", "gamma_ref", "crisis_bracket", "crisis_tol")
    keys += ("crisis_steps", "crisis_seeds", "lifetime_offsets", "n_lifetimes", "lifetime_n_max")
    r = crisis_sweep(gam, **{k: s[k] for k in keys}, settings=integrator_settings(cfg["integrator"]))
    sw, cascade, fit = r.sweep, r.cascade, r.fit
    dist = np.full(gam.size, np.nan)
    for i in distance_indices(s):
        st, pts = inputs[f"steps_{i}"], sw.points[i]
        good = np.isfinite(pts[:, 0])
        if good.any():
            basin, th, dth = (st[v].values for v in ("in_basin", "theta1", "dtheta1"))
            dist[i] = float(distance_to_complement(pts[good, 0], pts[good, 1], basin, th, dth).distance.min())

    def var(dims, values, units, long_name):
        return (dims, values, {"units": units, "long_name": long_name})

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
            "gamma", dist, "rad", "distance of the attractor to the complement of B (section)"
        ),
        "lifetime": var("gamma_above", r.lifetime, "steps", "mean steps before falling"),
        "lifetime_err": var("gamma_above", r.lifetime_err, "steps", "standard error of the mean"),
    }
    coords = {
        "gamma": var("gamma", gam, "rad", "slope gamma"),
        "gamma_above": var("gamma_above", r.gamma_above, "rad", "slope beyond the crisis"),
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
    reads=("sweep", "integrator"),
    per_gamma=False,
    build=build,
    extra_inputs=extra_inputs,
    summary=summary,
)
