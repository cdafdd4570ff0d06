"""robustness: how far the gait at one slope is from falling, the ways the field measures it
(walker.robustness): the three-outcome map of the steps store (walks / falls forward / falls
backward) with its shares, its basin entropy and its Wada test; the minimal fatal perturbation; the
fatal push along the step; the gait sensitivity norm; local basin stability.

The perturbation measures start from the stable period-1 gait; where it is unstable they start from
the attractor store's attractor (a stable period-p orbit: its points; chaotic: up to
``robustness.max_points`` of its samples, evenly spaced) -- attr ``point_source`` says which. The
fatal push, the gait sensitivity norm and local basin stability are taken from the first of those
points (the gait sensitivity norm only of a stable orbit: NaN at a chaotic attractor).
"""

from __future__ import annotations

import numpy as np

from ..config import integrator_settings, model_of
from .base import Stage, var

__all__ = ["STAGE", "build", "measure_points"]

KEYS = ("n_max", "resolution", "r_max", "n_directions", "phases", "gsn_steps", "lbs_radii", "lbs_samples")
KEYS += ("seed", "wada_q", "entropy_box", "max_points")
READS = ("gamma", "integrator") + tuple(f"robustness.{k}" for k in KEYS)
RAD, RATE = "rad", "rad / sqrt(l/g)"


def measure_points(att, max_points: int) -> tuple[np.ndarray | None, int, str]:
    """``(points, period, source)`` of the attractor store ``att``: None (the stable period-1 gait:
    walker finds it), a stable period-p orbit's points, or evenly spaced samples of a chaotic one."""
    a = att.attrs
    if bool(a.get("fell", True)):
        raise ValueError(f"the walker falls from its attractor at gamma={a.get('gamma')}: no gait to perturb")
    period, stable = int(a.get("period", 0)), bool(a.get("stable"))
    if period == 1 and stable:
        return None, 1, "stable period-1 gait"
    if period > 1 and stable:
        pts = np.column_stack([a["orbit_theta1"], a["orbit_dtheta1"]])
        return pts, period, f"stable period-{period} orbit (the period-1 gait is unstable)"
    pts = np.column_stack([att["theta1"].values, att["dtheta1"].values])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    pts = pts[np.linspace(0, len(pts) - 1, min(max_points, len(pts))).astype(int)]
    return pts, 0, f"{len(pts)} samples of the chaotic attractor (no stable periodic gait)"


def _boundary_share(labels, code) -> float:
    """The grid-resolution error of outcome ``code``'s share (:func:`walker.metrics.share_error`)."""
    from walker.metrics import share_error

    return share_error(labels == code, labels >= 0)


def _outcomes(cfg, ds, settings, model, capture=None):
    from walker import count_steps
    from walker import robustness as R
    from walker.frames import from_frame
    from walker.metrics import basin_entropy

    r, gamma = cfg["robustness"], cfg["gamma"]
    x, y, frame, n_max = ds["x"].values, ds["y"].values, ds.attrs["frame"], int(ds.attrs["n_max"])
    labels = R.outcome_labels(ds["steps"].values, ds["fall"].values, n_max)

    def compute(pts):
        th, dth = from_frame(pts[:, 0], pts[:, 1], frame)
        th, dth = np.ascontiguousarray(th, dtype=float), np.ascontiguousarray(dth, dtype=float)
        # the steps store's own early capture (exact for B): the refinement's points in B are
        # decided near the attractor, not after n_max strides
        steps, _, _, fall = count_steps(
            th, dth, gamma, n_max, settings=settings, model=model, capture=capture
        )
        return R.outcome_labels(steps, fall, n_max)

    wada = R.wada_test(labels, x=x, y=y, compute=compute, q_max=r["wada_q"], ignore=R.OUTCOME_NONE)
    ent = basin_entropy(np.where(labels < 0, 3, labels), r["entropy_box"])
    shares = R.outcome_shares(labels)
    names = ("walks", "forward", "backward")
    data = {
        "outcome": var(
            ("y", "x"), labels, "1", "outcome: 0 walks (B), 1 falls forward, 2 falls backward, -1 none"
        ),
        "S_b": var((), ent.S_b, "nat", "basin entropy of the three outcomes"),
        "S_bb": var((), ent.S_bb, "nat", "boundary basin entropy of the three outcomes"),
        "fractal": var((), ent.fractal, "1", "S_bb > ln 2 (sufficient test for a fractal boundary)"),
        "wada_W": var(("q", "seen"), wada.shares, "1", "W_j(q): share of boundary boxes seeing j outcomes"),
        "wada_W_all": var("q", wada.w_all, "1", "W_3(q): share of boundary boxes seeing every outcome"),
        "wada": var((), wada.wada, "1", f"Wada: W_3(q_max) >= {wada.threshold:g}"),
        "wada_n_boundary": var((), wada.n_boundary, "1", "boundary boxes of the grid (3 x 3 points)"),
    }
    for (code, long), name in zip(R.OUTCOMES.items(), names, strict=True):
        data[f"share_{name}"] = var((), shares[long], "1", f"share of the grid's starts that {long}")
        data[f"share_{name}_err"] = var(
            (),
            _boundary_share(labels, code),
            "1",
            "half the share of its starts on its boundary (grid error)",
        )
    coords = {
        "x": ("x", x, ds["x"].attrs),
        "y": ("y", y, ds["y"].attrs),
        "q": var("q", np.arange(wada.shares.shape[0]), "1", "refinement step of the Wada test"),
        "seen": var("seen", np.arange(1, wada.shares.shape[1] + 1), "1", "outcomes a boundary box sees"),
    }
    attrs = {
        "frame": frame,
        "steps_n_max": n_max,
        "wada_threshold": wada.threshold,
        "wada_labels": list(wada.labels),
        "wada_evaluations": int(wada.evaluations),
        "entropy_box": int(r["entropy_box"]),
        "n_boxes": int(ent.n_boxes),
        "n_boundary_boxes": int(ent.n_boundary_boxes),
        "outcomes": "0 keeps walking (B), 1 falls forward, 2 falls backward, -1 not on T(H)",
    }
    return data, coords, attrs


def _wcs(gamma, model, settings, n=400):
    """W^cs cap T(H) over theta1 in (gamma, 1]: analytic for the paper's model, else by bisection on
    the fall causes (walker.separatrix); ``(theta1, theta1', rule)``."""
    import walker
    from walker.separatrix import bisect_separatrix

    th = np.linspace(gamma + 1e-3, 1.0, n)
    if model.name == "simplest":
        return th, walker.wcs(th, gamma), "analytic: theta1' = -2 sin((theta1 - gamma) / 2)"
    dth = bisect_separatrix(th, gamma, tol=1e-9, settings=settings, model=model)
    return th, dth, "bisection on the fall causes (walker.separatrix.bisect_separatrix)"


def build(cfg: dict, inputs: dict):
    import xarray as xr

    from walker import robustness as R

    r, gamma = cfg["robustness"], cfg["gamma"]
    settings, model = integrator_settings(cfg["integrator"]), model_of(cfg)
    from .steps import prepare as steps_capture

    capture = steps_capture(cfg, {"attractor": inputs["attractor"]}).plan.index
    data, coords, attrs = _outcomes(cfg, inputs["steps"], settings, model, capture)
    pts, period, source = measure_points(inputs["attractor"], r["max_points"])
    first = None if pts is None else pts[0]
    kw = {"model": model, "settings": settings}
    mfp = R.minimal_fatal_perturbation(
        gamma,
        n_max=r["n_max"],
        point=pts,
        resolution=r["resolution"],
        r_max=r["r_max"],
        n_directions=r["n_directions"],
        **kw,
    )
    push = R.fatal_push(gamma, r["phases"], n_max=r["n_max"], point=first, resolution=r["resolution"], **kw)
    nan_steps = np.full(r["gsn_steps"], np.nan)
    if period >= 1:
        gsn = R.gait_sensitivity_norm(gamma, n_steps=r["gsn_steps"], point=first, period=period, **kw)
        g_norm, g_fd, g_dtau, g_dth, g_stable = gsn.norm, gsn.fd_norm, gsn.dtau, gsn.dtheta1, gsn.stable
    else:
        g_norm, g_fd, g_dtau, g_dth, g_stable = np.nan, np.nan, nan_steps, nan_steps, False
    lbs = R.local_basin_stability(
        gamma, r["lbs_radii"], n_samples=r["lbs_samples"], n_max=r["n_max"], point=first, seed=r["seed"], **kw
    )
    comp = ("component",)
    w_th, w_dth, w_rule = _wcs(gamma, model, settings)
    data |= {
        "wcs_dtheta1": var("s", w_dth, RATE, "theta1' on W^cs cap T(H)"),
        "mfp_radius": var((), mfp.radius, RAD, "minimal fatal perturbation (worst over the points)"),
        "mfp_mean_radius": var((), mfp.mean_radius, RAD, "its mean over the points"),
        "mfp_resolution": var((), mfp.resolution, RAD, "bracket width of a fatal radius (its error)"),
        "mfp_direction": var(comp, mfp.direction, "1", "unit direction (theta1, theta1') of it"),
        "mfp_point": var(comp, mfp.point, RAD, "the point it is measured from (theta1, theta1')"),
        "mfp_radii": var("point", mfp.radii, RAD, "minimal fatal perturbation from each point"),
        "mfp_theta1": var("point", mfp.points[:, 0], RAD, "theta1 of the point"),
        "mfp_dtheta1": var("point", mfp.points[:, 1], RATE, "theta1' of the point"),
        "fan_radius": var("fan", mfp.fan_radii, RAD, "first fatal radius of the worst point per direction"),
        "fan_phi": var("fan", mfp.fan_phis, "rad", "direction from the theta1 axis"),
        "push_forward": var("phase", push.forward, RATE, "smallest fatal forward push |Delta theta1'|"),
        "push_backward": var("phase", push.backward, RATE, "smallest fatal backward push Delta theta1'"),
        "push_resolution": var((), push.resolution, RATE, "bracket width of a fatal push (its error)"),
        "push_step_time": var((), push.step_time, "sqrt(l/g)", "step time of the pushed step"),
        "push_point": var(comp, push.point, RAD, "the point the pushed step starts from"),
        "gsn": var((), g_norm, "1", "gait sensitivity norm (linearized map)"),
        "gsn_fd": var((), g_fd, "1", "gait sensitivity norm of the simulated walk"),
        "gsn_err": var((), abs(g_norm - g_fd), "1", "|gsn - gsn_fd|: its error estimate"),
        "gsn_stable": var((), bool(g_stable), "1", "the gait is stable (else the GSN grows with the steps)"),
        "gsn_dtau": var("step", g_dtau, "sqrt(l/g) / rad", "d tau_n / d gamma per step"),
        "gsn_dtheta1": var("step", g_dth, "1", "d theta1(x_n+1) / d gamma per step"),
        "lbs_probability": var("radius", lbs.probability, "1", "local basin stability"),
        "lbs_error": var("radius", lbs.error, "1", "its Monte Carlo standard error"),
    }
    coords |= {
        "wcs_theta1": var("s", w_th, RAD, "theta1 on W^cs cap T(H)"),
        "phase": var("phase", push.phase, "1", "push phase (fraction of the step time)"),
        "radius": var("radius", lbs.radii, RAD, "radius of the disc around the point"),
        "step": var("step", np.arange(r["gsn_steps"]), "1", "step after the slope change"),
        "component": ("component", ["theta1", "dtheta1"]),
    }
    attrs |= {
        "point_source": source,
        "wcs_rule": w_rule,
        "period": int(period),
        "n_points": int(mfp.points.shape[0]),
        "n_max": int(r["n_max"]),
        "r_max": float(r["r_max"]),
        "n_directions": int(r["n_directions"]),
        "lbs_samples": int(r["lbs_samples"]),
        "seed": int(r["seed"]),
        "lbs_point": [float(v) for v in lbs.point],
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


STAGE = Stage(name="robustness", module_file=__file__, reads=READS, needs=("steps", "attractor"), build=build)
