"""Small datasets in the store schemas that ``pipeline.figures`` reads, for tests and visual checks.

``steps`` (and from it ``attractor``, ``contact``, ``preimage`` and ``metrics``) are real: computed
with ``walker.count_steps`` / ``walker.orbit`` on small grids. ``manifolds`` is the analytic
separatrix (with the Fig. 3 branches); ``linearized`` follows the paper's relations along PQ
(C1 = -0.2 + 13.3 C2, Theta(-Delta) from the linearized solution); ``sweep`` is synthetic (a
period-doubling cascade and a crisis). Variable names are exactly those the figures read (see the
docstring of ``pipeline.figures``).
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

import walker
from walker.paper import ROTATED_WINDOW

# frame, x range, y range (cell-centre grids span these edges)
GRIDS = {
    "section": ("section", (0.1, 1.0), (-1.0, -0.1)),
    "rotated": ("rotated", *ROTATED_WINDOW),
    "fig07": ("rotated", (-0.035, 0.015), (0.3, 1.0)),
    "zoom_fig05a": ("section", (0.30, 0.40), (-0.42, -0.30)),
    "zoom_fig05b": ("rotated", (-0.015, 0.008), (0.33, 0.5)),
    "zoom_fig07": ("rotated", (-0.012, 0.006), (0.33, 0.5)),
    "preimage": ("heelstrike", (-0.45, -0.12), (-0.7, -0.2)),
}


def centres(lo, hi, n):
    """``n`` cell centres of a uniform grid whose outer edges are ``lo`` and ``hi``."""
    h = (hi - lo) / n
    return lo + h * (np.arange(n) + 0.5)


def _grid(name, shape):
    frame, (x0, x1), (y0, y1) = GRIDS[name]
    x, y = centres(x0, x1, shape[1]), centres(y0, y1, shape[0])
    xx, yy = np.meshgrid(x, y)
    return frame, x, y, xx, yy


def steps_dataset(gamma, grid="rotated", shape=(40, 40), n_max=20, basin_check=None):
    """A real steps store: ``walker.count_steps`` on a ``shape`` grid of preset ``grid``."""
    frame, x, y, xx, yy = _grid(grid, shape)
    th, dth = walker.from_rotated(xx, yy) if frame == "rotated" else (xx, yy)
    steps, th_end, dth_end, fall = walker.count_steps(th, dth, gamma, n_max)
    check = basin_check or max(1, n_max // 4)
    dims = ("y", "x")
    return xr.Dataset(
        {
            "steps": (dims, steps.astype(np.int16)),
            "fall": (dims, fall.astype(np.int8)),
            "theta1_end": (dims, th_end),
            "dtheta1_end": (dims, dth_end),
            "in_basin": (dims, steps >= n_max),
            "survived_check": (dims, steps >= check),
        },
        coords={"x": ("x", x), "y": ("y", y), "theta1": (dims, th), "dtheta1": (dims, dth)},
        attrs={
            "stage": "steps",
            "frame": frame,
            "grid": grid,
            "n_max": int(n_max),
            "basin_check": int(check),
            "basin_rule": f"walked n_max={n_max} steps (and basin_check={check})",
            "gamma": float(gamma),
            "fall_codes": json.dumps({str(k): v for k, v in walker.FALL_CAUSES.items()}),
        },
    )


def manifolds_dataset(gamma, n=200, n_branch=120):
    """W^cs cap T(H) (analytic) plus the Fig. 3 branches of W^s, W^u and a few other stance orbits."""
    th = np.linspace(0.05, 1.05, n)
    d = walker.wcs(th, gamma)
    r = np.linspace(0.0, 0.6, n_branch)  # theta1 - gamma along each branch, from the saddle outwards
    ws_p, ws_m = gamma + r, gamma - r
    branches_th = np.stack([ws_p, ws_m, ws_p, ws_m])
    branches_d = np.stack([-2 * np.sin(r / 2), 2 * np.sin(r / 2), 2 * np.sin(r / 2), -2 * np.sin(r / 2)])
    orbits_th, orbits_d = [], []
    q = np.linspace(-0.6, 0.6, n_branch)
    for e in (0.97, 0.99, 1.01, 1.03):
        for sign in (1, -1):
            v2 = 2 * (e - np.cos(q))
            dd = np.where(v2 >= 0, sign * np.sqrt(np.abs(v2)), np.nan)
            orbits_th.append(gamma + q)
            orbits_d.append(dd)
    from walker.separatrix import gait_arc

    z = walker.periodic_orbit(gamma, 1).points[0]
    gt, gd, pre = gait_arc(z[0], z[1], gamma, 60)
    return xr.Dataset(
        {
            "gait_theta1": ("gait_p", gt),
            "gait_dtheta1": ("gait_p", gd),
            "dtheta1": ("s", d),
            "dtheta1_numeric": ("s", d + 1e-9 * np.sin(40 * th)),
            "u": ("s", th + d),
            "v": ("s", th - d),
            "branch_theta1": (("branch", "p"), branches_th),
            "branch_dtheta1": (("branch", "p"), branches_d),
            "orbit_theta1": (("orbit", "p"), np.stack(orbits_th)),
            "orbit_dtheta1": (("orbit", "p"), np.stack(orbits_d)),
        },
        coords={"theta1": ("s", th), "branch": ("branch", ["ws+", "ws-", "wu+", "wu-"])},
        attrs={
            "stage": "manifolds",
            "gamma": float(gamma),
            "max_abs_deviation": 1e-9,
            "gait_post": [float(z[0]), float(z[1])],
            "gait_pre": [float(pre[0]), float(pre[1])],
        },
    )


def attractor_dataset(steps, n_transient=200, n_keep=200):
    """The attractor from a point of B of a steps store, iterated with ``walker.orbit`` (real)."""
    gamma = float(steps.attrs["gamma"])
    inside = np.argwhere(np.asarray(steps["in_basin"].values))
    if inside.size == 0:
        raise ValueError(f"no basin point in the steps store at gamma={gamma}")
    j, i = inside[len(inside) // 2]
    start = float(steps["theta1_end"].values[j, i]), float(steps["dtheta1_end"].values[j, i])
    pts, times, fall = walker.orbit(*start, gamma, n_transient + n_keep)
    pts, times = pts[-n_keep:], np.r_[times, np.nan][-n_keep:]
    period = 0
    for p in (1, 2, 4, 8, 16):
        if np.max(np.abs(pts[p:] - pts[:-p])) < 1e-8:
            period = p
            break
    return xr.Dataset(
        {"theta1": ("sample", pts[:, 0]), "dtheta1": ("sample", pts[:, 1]), "step_time": ("sample", times)},
        attrs={
            "stage": "attractor",
            "gamma": gamma,
            "period": period,
            "lyapunov": -0.1 if period else 0.05,
            "multipliers_real": [0.3, 0.3] if period else [],
            "multipliers_imag": [0.2, -0.2] if period else [],
        },
    )


def contact_dataset(steps, attractor):
    """Closest approach of the attractor samples to the cells of the steps store outside B (the grid's
    answer, standing in for the measurement), with a small local grid around it."""
    out = ~np.asarray(steps["in_basin"].values).ravel()
    bt = np.asarray(steps["theta1"].values).ravel()[out]
    bd = np.asarray(steps["dtheta1"].values).ravel()[out]
    at, ad = np.asarray(attractor["theta1"].values), np.asarray(attractor["dtheta1"].values)
    dist2 = (at[:, None] - bt[None, :]) ** 2 + (ad[:, None] - bd[None, :]) ** 2
    k = np.argmin(dist2.min(axis=1))
    m = np.argmin(dist2[k])
    d = float(np.sqrt(dist2[k, m]))
    lx, ly = at[k] + np.linspace(-d, d, 8), ad[k] + np.linspace(-d, d, 8)
    gx, gy = np.meshgrid(lx, ly)
    local = np.hypot(gx - bt[m], gy - bd[m]) > 0.5 * d

    def v0(x):
        return ((), float(x))

    return xr.Dataset(
        {
            "theta1": ("sample", at),
            "dtheta1": ("sample", ad),
            "distance": ("sample", np.sqrt(dist2.min(axis=1))),
            "min_distance": v0(d),
            "min_distance_lower": v0(0.9 * d),
            "contact_theta1": v0(at[k]),
            "contact_dtheta1": v0(ad[k]),
            "boundary_theta1": v0(bt[m]),
            "boundary_dtheta1": v0(bd[m]),
            "local_in_basin": (("local_y", "local_x"), local),
        },
        coords={"local_x": ("local_x", lx), "local_y": ("local_y", ly)},
        attrs={"stage": "contact", "gamma": float(steps.attrs["gamma"]), "resolution": 2 * d / 7},
    )


def preimage_dataset(gamma, shape=(40, 40), n_max=5):
    """T^-1(D) in heelstrike coordinates (theta1-, theta1'-): T of each point counted with walker (real)."""
    _, x, y, xx, yy = _grid("preimage", shape)
    th_plus, dth_plus = -xx, yy * np.cos(2 * xx)  # the jump T of DESIGN.md on (theta1, theta1')
    steps, _, _, _ = walker.count_steps(th_plus, dth_plus, gamma, n_max)
    dims = ("y", "x")
    return xr.Dataset(
        {"in_preimage": (dims, steps >= 1), "steps_after": (dims, steps.astype(np.int16))},
        coords={"x": ("x", x), "y": ("y", y)},
        attrs={"stage": "preimage", "frame": "heelstrike", "gamma": float(gamma), "n_max": int(n_max)},
    )


def linearized_dataset(gamma, n=60):
    """The real linearized analysis along PQ (walker.linearized.along_segment), stored as the stage does."""
    from walker.linearized import along_segment

    out = along_segment(gamma, n)
    data = {k: ("sample", np.asarray(v, dtype=bool if k == "on_branch" else float)) for k, v in out.items()}
    return xr.Dataset(data, attrs={"stage": "linearized", "gamma": float(gamma)})


def sweep_dataset(n_gamma=80, n_sample=64, seed=0):
    """Synthetic sweep: a period-doubling cascade (logistic-like), a crisis at 0.01905 and transients."""
    rng = np.random.default_rng(seed)
    g = np.linspace(0.009, 0.0192, n_gamma)
    doublings = [0.0152, 0.01745, 0.01805]
    gamma_c = 0.01905
    th = np.full((n_gamma, n_sample), np.nan)
    period = np.zeros(n_gamma, dtype=int)
    for i, gi in enumerate(g):
        if gi > gamma_c:
            continue
        base = 0.15 + 8.0 * (gi - 0.009)
        p = 1 + sum(gi > d for d in doublings)
        if gi > 0.0184:
            th[i] = base + 0.02 * rng.standard_normal(n_sample)
            period[i] = 0
        else:
            per = 2 ** (p - 1)
            offs = np.linspace(-1, 1, per) * 0.01 * (p - 1)
            th[i] = base + np.resize(offs, n_sample)
            period[i] = per
    gd = np.r_[g[::10], [0.0187, 0.019, 0.01903]]
    dist = np.where(gd <= gamma_c, 0.004 * np.clip(gamma_c - gd, 0, None) / (gamma_c - g[0]) + 1e-5, np.nan)
    above = gamma_c + np.geomspace(1e-6, 1e-4, 8)
    life = 3.0 * (above - gamma_c) ** -0.5
    return xr.Dataset(
        {
            "theta1": (("gamma", "sample"), th),
            "dtheta1": (("gamma", "sample"), -th - 0.01),
            "period": ("gamma", period),
            "lyapunov": ("gamma", np.where(period == 0, 0.1, -0.2)),
            "boundary_distance": ("gamma_d", dist),
            "boundary_distance_lower": ("gamma_d", 0.95 * dist),
            "boundary_distance_grid": ("gamma_d", dist + 2e-4),
            "lifetime": ("gamma_above", life),
            "lifetime_err": ("gamma_above", 0.1 * life),
        },
        coords={"gamma": ("gamma", g), "gamma_above": ("gamma_above", above), "gamma_d": ("gamma_d", gd)},
        attrs={
            "stage": "sweep",
            "period_doublings": doublings,
            "feigenbaum_ratios": [4.5],
            "lifetime_exponent_err": 0.05,
            "gamma_c": gamma_c,
            "gamma_c_lo": 0.01904,
            "gamma_c_hi": 0.01906,
            "lifetime_exponent": 0.5,
            "lifetime_prefactor": 3.0,
        },
    )


def metrics_dataset(steps):
    """Areas and widths measured on a (rotated) steps store; a synthetic f(eps) with its fit."""
    x, y = np.asarray(steps["x"].values), np.asarray(steps["y"].values)
    dx, dy = abs(x[1] - x[0]), abs(y[1] - y[0])
    in_d = np.asarray(steps["steps"].values) >= 1
    in_b = np.asarray(steps["in_basin"].values)
    cell = dx * dy / 2.0  # du dv = 2 dtheta1 dtheta1'
    eps = np.geomspace(1e-6, 1e-3, 7)
    alpha = 0.25 + 10 * (float(steps.attrs["gamma"]) - 0.011)
    return xr.Dataset(
        {
            "area_D": ((), in_d.sum() * cell),
            "area_B": ((), in_b.sum() * cell),
            "alpha": ((), alpha),
            "alpha_stderr": ((), 0.02),
            "alpha_grid_err": ((), 0.03),
            "f_prefactor": ((), 2.0),
            "S_b": ((), 0.55),  # synthetic basin entropies, either side of ln 2
            "S_bb": ((), 0.85),
            "f_eps": ("eps", 2.0 * eps**alpha),
            "width_D": ("v", in_d.sum(axis=1) * dx),
            "width_B": ("v", in_b.sum(axis=1) * dx),
            "clipped_D": ("v", np.arange(y.size) > 0.9 * y.size),
            "clipped_B": ("v", np.zeros(y.size, bool)),
        },
        coords={"eps": ("eps", eps), "v": ("v", y)},
        attrs={"stage": "metrics", "gamma": float(steps.attrs["gamma"]), "grid": "rotated"},
    )


def terrain_map_dataset(steps, walkers=8, survive=5):
    """A ``terrain_map`` store on the grid of ``steps``, standing in for rough ground: a start that
    walked s steps on flat ground lasts about s here, so P(at least ``survive`` steps) is the
    fraction of ``walkers`` whose count s - k (k = 0 .. walkers - 1) reaches ``survive``; zero
    outside D and where s < survive."""
    s = np.asarray(steps["steps"].values, dtype=float)
    k = np.arange(walkers)[:, None, None]
    lasted = np.clip(s[None] - k, 0, None)
    dims = ("y", "x")
    return xr.Dataset(
        {
            "mean_steps": (dims, lasted.mean(axis=0)),
            "p_survive": (dims, (lasted >= survive).mean(axis=0)),
        },
        coords={"x": steps["x"], "y": steps["y"]},
        attrs={
            "stage": "terrain_map",
            "frame": steps.attrs["frame"],
            "sigma": 0.002,
            "walkers": int(walkers),
            "map_survive": int(survive),
            "gamma": float(steps.attrs["gamma"]),
        },
    )


def build_data(specs, shape=(40, 40), n_max=20, zoom_shape=None):
    """Datasets for every Need of ``specs`` (a dict keyed by the same Need objects' values)."""
    zoom_shape = zoom_shape or shape
    steps_cache, data = {}, {}

    def steps(gamma, grid):
        key = (gamma, grid)
        if key not in steps_cache:
            sh = zoom_shape if grid.startswith("zoom") else shape
            steps_cache[key] = steps_dataset(gamma, grid, sh, n_max)
        return steps_cache[key]

    sweep = None
    for spec in specs:
        for need in spec.needs:
            if need in data:
                continue
            g = need.gamma
            if need.stage == "steps":  # the rough-terrain map's own grid: the rotated window here
                data[need] = steps(g, "rotated" if need.grid == "terrain" else need.grid)
            elif need.stage == "manifolds":
                data[need] = manifolds_dataset(g)
            elif need.stage == "attractor":
                data[need] = attractor_dataset(steps(g, "rotated"))
            elif need.stage == "contact":
                data[need] = contact_dataset(steps(g, "rotated"), attractor_dataset(steps(g, "rotated")))
            elif need.stage == "preimage":
                data[need] = preimage_dataset(g, shape)
            elif need.stage == "linearized":
                data[need] = linearized_dataset(g)
            elif need.stage == "sweep":
                sweep = sweep if sweep is not None else sweep_dataset()
                data[need] = sweep
            elif need.stage == "metrics":
                data[need] = metrics_dataset(steps(g, need.grid or "rotated"))
            elif need.stage == "terrain_map":
                data[need] = terrain_map_dataset(steps(g, "rotated"))
            else:
                raise ValueError(f"no test data builder for stage {need.stage!r}")
    return data
