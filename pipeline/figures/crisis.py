"""The boundary crisis over gamma, from a ``sweep`` store (gamma=None, grid=None).

Reads: coord ``gamma``; dims ``("gamma", "sample")``: ``theta1``, ``dtheta1`` (attractor samples, NaN
padded; NaN everywhere where no attractor was found); per gamma: ``period`` (0 = not periodic),
``lyapunov``; dim ``gamma_d`` (the distance slopes) with ``boundary_distance`` (the measured closest
approach of the attractor to the complement of B, section coordinates), ``boundary_distance_lower``,
``boundary_distance_grid``; dim ``gamma_above`` (slopes beyond the crisis) with ``lifetime`` (mean steps of the chaotic
transient) and optional ``lifetime_err``. attrs: ``period_doublings`` (list of gamma), ``gamma_c``,
``gamma_c_lo``, ``gamma_c_hi`` (bracket), ``lifetime_exponent``, ``lifetime_prefactor`` (fit
lifetime = prefactor * (gamma - gamma_c) ** -exponent).
"""

from __future__ import annotations

import numpy as np

from .base import FigureSpec, Need, Number, new_figure
from .panels import dot_handle, letter
from .stores import attr_list, scalar

SWEEP = Need("sweep", None, None)
GAMMA_C = Number(
    "boundary-crisis slope gamma_c",
    SWEEP,
    "attr:gamma_c",
    "rad",
    lower="attr:gamma_c_lo",
    upper="attr:gamma_c_hi",
    note="the bracket's midpoint; the criterion is in the store's crisis_criterion",
    fmt=".7g",
)
DOUBLINGS = Number("period-doubling slopes", SWEEP, "attr:period_doublings", "rad", fmt=".6g")
EXPONENT = Number(
    "exponent of the lifetime power law",
    SWEEP,
    "attr:lifetime_exponent",
    "1",
    note="least squares, log-log",
    fmt=".3g",
)


DOT_SIZE = 4.0  # points^2 of the bifurcation diagram's dots (2 points across), its legend marker's too


def _gamma_limits(ax, g):
    """x limits over the swept slopes, padded so that the end points stay visible."""
    lo, hi = float(np.nanmin(g)), float(np.nanmax(g))
    pad = 0.02 * (hi - lo) if hi > lo else 1e-4
    ax.set_xlim(lo - pad, hi + pad)


def _mark_crisis(ax, ds, shown, doublings=True):
    if doublings:
        for i, g in enumerate(attr_list(ds, "period_doublings")):
            ax.axvline(g, color="#2b5fb4", lw=0.9, ls="--", label="period doubling" if i == 0 else None)
    gc, lo, hi = scalar(ds, "gamma_c"), scalar(ds, "gamma_c_lo"), scalar(ds, "gamma_c_hi")
    if np.isfinite(lo) and np.isfinite(hi):
        ax.axvspan(lo, hi, color="red", alpha=0.15, lw=0)
    if np.isfinite(gc):
        ax.axvline(gc, color="red", lw=1.2, label=rf"$\gamma_c$ = {shown['gamma_c'].text}")


def bifurcation(data, shown):
    """Attractor samples theta1 versus gamma, period doublings and gamma_c marked."""
    ds = data[SWEEP]
    g = np.asarray(ds["gamma"].values, dtype=float)
    th = ds["theta1"].transpose("gamma", "sample").values
    gg = np.broadcast_to(g[:, None], th.shape)
    fig = new_figure(7.5, 4.8)
    ax = fig.subplots()
    ok = np.isfinite(th)
    ax.scatter(gg[ok], th[ok], s=DOT_SIZE, c="k", linewidths=0)
    _mark_crisis(ax, ds, shown)
    _gamma_limits(ax, g)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\theta_1$ on the attractor (start of step)")
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=[dot_handle(DOT_SIZE, "attractor"), *handles], loc="upper left", fontsize=8)
    ax.set_title("bifurcation diagram: period-doubling cascade and boundary crisis", fontsize=10)
    return fig


def distance(data, shown):
    """The measured closest approach of the attractor to the complement of B versus gamma (log
    scale, error bars from the measurement), with gamma_c's bracket; and versus gamma_c - gamma."""
    ds = data[SWEEP]
    g = np.asarray(ds["gamma_d"].values, dtype=float)
    d = np.asarray(ds["boundary_distance"].values, dtype=float)
    lo = np.asarray(ds["boundary_distance_lower"].values, dtype=float)
    grid = np.asarray(ds["boundary_distance_grid"].values, dtype=float)
    ok = np.isfinite(d) & (d > 0)
    fig = new_figure(11.0, 4.6)
    ax, ax2 = fig.subplots(1, 2)
    err = np.vstack([d - np.where(np.isfinite(lo), lo, d), np.zeros_like(d)])
    ax.errorbar(
        g[ok], d[ok], yerr=err[:, ok], fmt="o-", color="k", ms=4, lw=1, capsize=2, label="measured", zorder=5
    )
    ax.plot(g[ok], grid[ok], "s", color="0.6", mfc="none", ms=4, label="the distance grid's own estimate")
    _mark_crisis(ax, ds, shown, doublings=False)
    ax.set_yscale("log")
    _gamma_limits(ax, np.r_[g[ok], scalar(ds, "gamma_c_hi")])
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"closest approach of the attractor to $\mathbb{R}^2 \setminus B$ (rad)")
    ax.legend(loc="lower left", fontsize=8)
    letter(ax, "A")
    gc = scalar(ds, "gamma_c")
    below = ok & (g < gc)
    if below.any():
        x = gc - g[below]
        ax2.errorbar(x, d[below], yerr=err[:, below], fmt="o", color="k", ms=4, capsize=2)
        ax2.set_xscale("log")
        ax2.set_yscale("log")
    ax2.set_xlabel(r"$\gamma_c - \gamma$")
    ax2.set_ylabel("closest approach (rad)")
    ax2.set_title(rf"approach to the crisis, $\gamma_c$ = {shown['gamma_c'].text}", fontsize=9)
    letter(ax2, "B")
    return fig


def lifetime(data, shown):
    """Mean lifetime beyond the crisis versus gamma - gamma_c (log-log), with the power-law fit."""
    ds = data[SWEEP]
    gc = scalar(ds, "gamma_c")
    x = np.asarray(ds["gamma_above"].values, dtype=float) - gc
    tau = np.asarray(ds["lifetime"].values, dtype=float)
    ok = (x > 0) & np.isfinite(tau) & (tau > 0)
    fig = new_figure(6.4, 4.6)
    ax = fig.subplots()
    if "lifetime_err" in ds:
        err = np.asarray(ds["lifetime_err"].values, dtype=float)
        ax.errorbar(x[ok], tau[ok], yerr=err[ok], fmt="o", color="k", ms=4, capsize=2, label="mean lifetime")
    else:
        ax.plot(x[ok], tau[ok], "o", color="k", ms=4, label="mean lifetime")
    a, zeta = scalar(ds, "lifetime_prefactor"), scalar(ds, "lifetime_exponent")
    if np.isfinite(a) and np.isfinite(zeta) and ok.any():
        xs = np.geomspace(x[ok].min(), x[ok].max(), 50)
        ax.plot(
            xs,
            a * xs**-zeta,
            color="red",
            lw=1.3,
            label=rf"fit $\propto(\gamma-\gamma_c)^{{-{shown['exponent'].text}}}$",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\gamma-\gamma_c$")
    ax.set_ylabel("mean steps before falling (chaotic transient)")
    ax.legend(loc="upper right", fontsize=8)
    return fig


SPECS = [
    FigureSpec(
        name="crisis_bifurcation",
        caption="Bifurcation diagram: attractor points theta1 of the stride map versus gamma, with the "
        "period-doubling slopes (blue dashed) and the boundary-crisis slope gamma_c (red, its bracket "
        "shaded).",
        needs=(SWEEP,),
        draw=bifurcation,
        numbers={"gamma_c": GAMMA_C, "doublings": DOUBLINGS},
    ),
    FigureSpec(
        name="crisis_distance",
        caption="A: the closest approach of the attractor to the complement of the basin B versus gamma "
        "(log scale), measured at each distance slope of the sweep by local refinement around the grid's "
        "closest approach (error bars: down to the finest local grid's resolution; grey squares: what the "
        "distance grid alone says), falling towards zero as gamma nears the boundary crisis gamma_c (red, its "
        "bracket shaded), where the attractor touches the boundary of B. B: the same against gamma_c - gamma, "
        "log-log. Distances are over the attractor store's samples.",
        needs=(SWEEP,),
        draw=distance,
        numbers={"gamma_c": GAMMA_C},
    ),
    FigureSpec(
        name="crisis_lifetime",
        caption="Beyond the crisis: mean number of steps of the chaotic transient versus gamma - gamma_c "
        "(log-log), with the fitted power law.",
        needs=(SWEEP,),
        draw=lifetime,
        numbers={"exponent": EXPONENT},
    ),
]
