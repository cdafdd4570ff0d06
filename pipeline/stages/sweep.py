"""sweep (task=crisis): attractors over gamma, the period-doubling cascade, the boundary crisis gamma_c,
transient lifetimes beyond it and their power law, and the attractor's distance to the complement of B."""

from __future__ import annotations

from .base import Stage


def _available() -> bool:
    try:
        import walker.bifurcation  # noqa: F401
        import walker.metrics  # noqa: F401
        from walker.orbits import period_doubling_cascade  # noqa: F401
    except ImportError:
        return False
    return True


def sweep_gammas(s: dict):
    import numpy as np

    return np.linspace(s["gamma"][0], s["gamma"][1], s["n_gamma"])


def distance_indices(s: dict) -> list[int]:
    """Indices of the sweep slopes at which the distance to the complement of B is measured."""
    return list(range(0, s["n_gamma"], s["distance_every"])) if s["distance_every"] else []


def extra_inputs(cfg: dict) -> dict:
    """A steps store (grid ``sweep.distance_grid``) at every distance slope of the sweep."""
    from ..tasks import with_overrides

    s = cfg["sweep"]
    g = sweep_gammas(s)
    return {
        f"steps_{i}": ("steps", with_overrides(cfg, float(g[i]), s["distance_grid"]))
        for i in distance_indices(s)
    }


def _crisis(s, ref_points, settings):
    from walker.bifurcation import attractor_survives, bisect_crisis

    def survives(g):
        return attractor_survives(g, ref_points, s["crisis_steps"], s["crisis_seeds"], settings=settings)

    try:
        return bisect_crisis(survives, s["crisis_bracket"][0], s["crisis_bracket"][1], s["crisis_tol"]), ""
    except ValueError as exc:  # bracket does not hold at these settings: say so in the store
        return (float("nan"), float("nan")), str(exc)


def build(cfg: dict, inputs: dict):
    import numpy as np
    import xarray as xr

    from walker.attractor import attractor, perturbed_starts
    from walker.bifurcation import fit_lifetime_exponent, follow_attractor, transient_lifetimes
    from walker.metrics import distance_to_complement
    from walker.orbits import period_doubling_cascade

    from .. import grids
    from ..results import open_path

    s = cfg["sweep"]
    settings = grids.settings(cfg["integrator"])
    gam = sweep_gammas(s)
    sw = follow_attractor(gam, s["n_transient"], s["n_samples"], seed=0, settings=settings)
    cascade = period_doubling_cascade(s["n_doublings"], settings=settings) if s["n_doublings"] else None
    ref = attractor(s["gamma_ref"], s["n_transient"], s["n_samples"], 0, settings=settings)
    (lo, hi), crisis_error = (
        _crisis(s, ref.points, settings) if not ref.fell else ((np.nan, np.nan), "no attractor")
    )
    gamma_c = 0.5 * (lo + hi)
    above = gamma_c + np.asarray(s["lifetime_offsets"], dtype=float)
    life, life_err = np.full(above.size, np.nan), np.full(above.size, np.nan)
    if np.isfinite(gamma_c):
        starts = perturbed_starts(ref.points, s["n_lifetimes"], 1e-9, 0)
        for k, g in enumerate(above):
            t = transient_lifetimes(g, starts, s["lifetime_n_max"], settings=settings).astype(float)
            life[k], life_err[k] = t.mean(), t.std(ddof=1) / np.sqrt(t.size) if t.size > 1 else np.nan
    ok = np.isfinite(life) & (life > 0) & (life < s["lifetime_n_max"])
    fit = fit_lifetime_exponent(above[ok], life[ok], gamma_c) if ok.sum() >= 2 else None
    dist = np.full(gam.size, np.nan)
    for i in distance_indices(s):
        st = open_path(inputs[f"steps_{i}"])
        pts = sw.points[i]
        good = np.isfinite(pts[:, 0])
        if good.any():
            near = distance_to_complement(
                pts[good, 0], pts[good, 1], st["in_basin"].values, st["theta1"].values, st["dtheta1"].values
            )
            dist[i] = float(near.distance.min())
    mult = np.asarray(sw.multipliers)
    return xr.Dataset(
        {
            "theta1": (
                ("gamma", "sample"),
                sw.points[..., 0],
                {"units": "rad", "long_name": "attractor theta1"},
            ),
            "dtheta1": (
                ("gamma", "sample"),
                sw.points[..., 1],
                {"units": "rad / sqrt(l/g)", "long_name": "attractor theta1'"},
            ),
            "period": ("gamma", sw.period, {"units": "1", "long_name": "period (0 = not periodic)"}),
            "lyapunov": (
                "gamma",
                sw.lyapunov,
                {"units": "1 / step", "long_name": "largest Lyapunov exponent"},
            ),
            "fell": ("gamma", sw.fell, {"units": "1", "long_name": "no attractor found (the walker fell)"}),
            "multiplier_abs": (
                ("gamma", "k"),
                np.abs(mult),
                {"units": "1", "long_name": "|multipliers| of the periodic orbit"},
            ),
            "boundary_distance": (
                "gamma",
                dist,
                {"units": "rad", "long_name": "distance of the attractor to the complement of B (section)"},
            ),
            "lifetime": ("gamma_above", life, {"units": "steps", "long_name": "mean steps before falling"}),
            "lifetime_err": (
                "gamma_above",
                life_err,
                {"units": "steps", "long_name": "standard error of the mean"},
            ),
        },
        coords={
            "gamma": ("gamma", gam, {"units": "rad", "long_name": "slope gamma"}),
            "gamma_above": ("gamma_above", above, {"units": "rad", "long_name": "slope beyond the crisis"}),
        },
        attrs={
            "period_doublings": [] if cascade is None else [float(g) for g in cascade.gammas],
            "feigenbaum_ratios": [] if cascade is None else [float(r) for r in cascade.ratios],
            "gamma_c": float(gamma_c),
            "gamma_c_lo": float(lo),
            "gamma_c_hi": float(hi),
            "crisis_error": crisis_error,
            "crisis_criterion": f"{s['crisis_seeds']} perturbed attractor samples at "
            f"gamma_ref={s['gamma_ref']} "
            f"all take {s['crisis_steps']} steps",
            "lifetime_exponent": float(fit.alpha) if fit else float("nan"),
            "lifetime_exponent_err": float(fit.alpha_err) if fit else float("nan"),
            "lifetime_prefactor": float(np.exp(fit.log_prefactor)) if fit else float("nan"),
        },
    )


def summary(ds) -> dict:
    """The small JSON summary written next to the sweep store."""
    keys = ("period_doublings", "feigenbaum_ratios", "gamma_c", "gamma_c_lo", "gamma_c_hi", "crisis_error")
    out = {k: ds.attrs[k] for k in keys}
    out.update({k: ds.attrs[k] for k in ("lifetime_exponent", "lifetime_exponent_err", "lifetime_prefactor")})
    return out


STAGE = Stage(
    name="sweep",
    module_file=__file__,
    reads=("sweep", "integrator"),
    per_gamma=False,
    build=build,
    available=_available,
    extra_inputs=extra_inputs,
    summary=summary,
)

__all__ = ["STAGE", "build", "summary", "sweep_gammas", "distance_indices", "extra_inputs"]
