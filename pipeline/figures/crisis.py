"""The boundary crisis over gamma, from a ``sweep`` store (gamma=None, grid=None).

Reads: coord ``gamma``; dims ``("gamma", "sample")``: ``theta1``, ``dtheta1`` (attractor samples, NaN
padded; NaN everywhere where no attractor was found); per gamma: ``period`` (0 = not periodic),
``lyapunov``, ``boundary_distance`` (distance of the attractor to the complement of B, section
coordinates); dim ``gamma_above`` (slopes beyond the crisis) with ``lifetime`` (mean steps of the chaotic
transient) and optional ``lifetime_err``. attrs: ``period_doublings`` (list of gamma), ``gamma_c``,
``gamma_c_lo``, ``gamma_c_hi`` (bracket), ``lifetime_exponent``, ``lifetime_prefactor`` (fit
lifetime = prefactor * (gamma - gamma_c) ** -exponent).
"""

from __future__ import annotations

import numpy as np

from .base import FigureSpec, Need, attr_list, new_figure, scalar

SWEEP = Need("sweep", None, None)


def _gamma_limits(ax, g):
    """x limits over the swept slopes, padded so that the end points stay visible."""
    lo, hi = float(np.nanmin(g)), float(np.nanmax(g))
    pad = 0.02 * (hi - lo) if hi > lo else 1e-4
    ax.set_xlim(lo - pad, hi + pad)


def _mark_crisis(ax, ds, doublings=True):
    if doublings:
        for i, g in enumerate(attr_list(ds, "period_doublings")):
            ax.axvline(g, color="#2b5fb4", lw=0.9, ls="--", label="period doubling" if i == 0 else None)
    gc, lo, hi = scalar(ds, "gamma_c"), scalar(ds, "gamma_c_lo"), scalar(ds, "gamma_c_hi")
    if np.isfinite(lo) and np.isfinite(hi):
        ax.axvspan(lo, hi, color="red", alpha=0.15, lw=0)
    if np.isfinite(gc):
        ax.axvline(gc, color="red", lw=1.2, label=rf"$\gamma_c = {gc:.6g}$")


def bifurcation(data):
    """Attractor samples theta1 versus gamma, period doublings and gamma_c marked."""
    ds = data[SWEEP]
    g = np.asarray(ds["gamma"].values, dtype=float)
    th = ds["theta1"].transpose("gamma", "sample").values
    gg = np.broadcast_to(g[:, None], th.shape)
    fig = new_figure(7.5, 4.8)
    ax = fig.subplots()
    ok = np.isfinite(th)
    ax.scatter(gg[ok], th[ok], s=1.5, c="k", linewidths=0, label="attractor")
    _mark_crisis(ax, ds)
    _gamma_limits(ax, g)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\theta_1$ on the attractor (start of step)")
    ax.legend(loc="upper left", fontsize=8, markerscale=8)
    ax.set_title("bifurcation diagram: period-doubling cascade and boundary crisis", fontsize=10)
    return fig


def distance(data):
    """Distance of the attractor to the complement of B versus gamma."""
    ds = data[SWEEP]
    g = np.asarray(ds["gamma"].values, dtype=float)
    dist = np.asarray(ds["boundary_distance"].values, dtype=float)
    fig = new_figure(6.4, 4.4)
    ax = fig.subplots()
    ok = np.isfinite(dist)  # the distance may be measured at every k-th slope only
    ax.plot(g[ok], dist[ok], "o-", color="k", ms=4, lw=1, label="distance to the complement of $B$", zorder=5)
    _mark_crisis(ax, ds, doublings=False)
    _gamma_limits(ax, g)
    top = float(np.nanmax(dist)) if ok.any() else 1.0
    ax.set_ylim(0, 1.15 * top if top > 0 else 1.0)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"distance of the attractor to $\partial B$")
    ax.legend(loc="best", fontsize=8)
    return fig


def lifetime(data):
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
            xs, a * xs**-zeta, color="red", lw=1.3, label=rf"fit $\propto(\gamma-\gamma_c)^{{-{zeta:.3g}}}$"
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
    ),
    FigureSpec(
        name="crisis_distance",
        caption="Distance of the attractor to the complement of the basin B versus gamma: it reaches zero at "
        "the boundary crisis gamma_c (red), where the attractor touches the boundary of B.",
        needs=(SWEEP,),
        draw=distance,
    ),
    FigureSpec(
        name="crisis_lifetime",
        caption="Beyond the crisis: mean number of steps of the chaotic transient versus gamma - gamma_c "
        "(log-log), with the fitted power law.",
        needs=(SWEEP,),
        draw=lifetime,
    ),
]
