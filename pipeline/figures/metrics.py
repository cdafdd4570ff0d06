"""Measures of D and B over gamma, from one ``metrics`` store per gamma (grid "rotated").

Each store reads: scalars (0-d variables or attrs) ``area_D``, ``area_B`` (section coordinates,
rad^2/time; optional ``area_D_err``, ``area_B_err``, and ``area_S`` over dim ``n``), ``S_b``, ``S_bb``
(optional: basin entropies), ``alpha`` (uncertainty exponent of the boundary of B), ``alpha_stderr``
(optional: ``alpha_all``, ``alpha_all_stderr``, the fit over every shift; ``alpha_grid_err``, its
grid-convergence error),
``f_prefactor`` (fit f = f_prefactor * eps ** alpha; attr ``fit_range``: the eps it was fitted on);
dim ``eps`` with ``f_eps`` (fraction of eps-uncertain points); dim ``v`` (theta1 - theta1') with
``width_D``, ``width_B`` (widths along theta1 + theta1' of D and B at that v).
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps

from .base import COLOR_S, FigureSpec, Need, Number, letter, new_figure, scalar

METRICS_GAMMAS = (0.011, 0.016, 0.0178, 0.0187, 0.019, 0.01903)
NEEDS = tuple(Need("metrics", g, "rotated") for g in METRICS_GAMMAS)
ALPHAS = {
    f"alpha_{g:g}": Number(
        f"uncertainty exponent of B's boundary at gamma = {g:g}",
        n,
        "var:alpha",
        "1",
        note="least squares on the largest linear region of log f (metrics.alpha_fit)",
        error="var:alpha_stderr",
        fmt=".3f",
    )
    for g, n in zip(METRICS_GAMMAS, NEEDS, strict=True)
}


def _stores(data):
    """(gamma, dataset) pairs of the metrics stores, in increasing gamma."""
    return sorted(((float(n.gamma), data[n]) for n in NEEDS if n in data), key=lambda t: t[0])


def _colors(n):
    cmap = colormaps["plasma"]
    return [cmap(0.85 * i / max(n - 1, 1)) for i in range(n)]


def _err(d, name):
    return scalar(d, name + "_err", 0.0) if (name + "_err") in d.variables else 0.0


def areas_alpha(data, shown):
    """Areas of D, B, S^-n(D) (section coordinates, with their grid-convergence errors), the
    uncertainty exponent alpha and the boundary basin entropy S_bb versus gamma."""
    st = _stores(data)
    g = np.array([t[0] for t in st])
    has_sbb = any("S_bb" in d.variables for _, d in st)
    fig = new_figure(7.0, 8.0 if has_sbb else 6.0)
    axes = fig.subplots(3 if has_sbb else 2, 1, sharex=True)
    ax1, ax2 = axes[0], axes[1]
    for name, mark, color, label in (
        ("area_D", "o-", "#e07070", r"$D$"),
        ("area_B", "s-", "#9b0d0d", r"$B$"),
    ):
        vals = [scalar(d, name) for _, d in st]
        errs = [_err(d, name) for _, d in st]
        ax1.errorbar(g, vals, yerr=errs, fmt=mark, color=color, capsize=3, label=label)
    ns = sorted({int(n) for _, d in st if "area_S" in d.variables for n in d["n"].values})
    for n in [n for n in ns if n in COLOR_S]:
        vals = [float(d["area_S"].sel(n=n)) if "area_S" in d.variables else np.nan for _, d in st]
        ax1.plot(g, vals, "^--", color=COLOR_S[n], ms=4, label=rf"$S^{{-{n}}}(D)$")
    ax1.set_yscale("log")
    ax1.set_ylabel(r"area in $(\theta_1, \dot\theta_1)$")
    ax1.legend(loc="best", fontsize=8)
    alpha = np.array([scalar(d, "alpha") for _, d in st])
    err = np.array([scalar(d, "alpha_stderr", 0.0) for _, d in st])
    grid_err = np.array([scalar(d, "alpha_grid_err", np.nan) for _, d in st])
    if np.isfinite(grid_err).any():
        # The fit's standard error alone understates alpha's spread between independent grids
        # (docs/metrics.md: up to 0.02 where it says 0.005-0.009): the wide pale bar adds the
        # grid-convergence error in quadrature.
        total = np.hypot(np.nan_to_num(err), np.nan_to_num(grid_err))
        ax2.errorbar(
            g,
            alpha,
            yerr=total,
            fmt="none",
            ecolor="#c8c8c8",
            elinewidth=5,
            zorder=0,
            label=r"$\pm$ stderr $\oplus$ grid error",
        )
    ax2.errorbar(
        g,
        alpha,
        yerr=np.nan_to_num(err),
        fmt="o-",
        color="k",
        capsize=3,
        label=r"$\alpha$ (linear region) $\pm$ stderr",
    )
    alpha_all = np.array([scalar(d, "alpha_all") for _, d in st])
    if np.isfinite(alpha_all).any():
        err_all = np.array([scalar(d, "alpha_all_stderr", 0.0) for _, d in st])
        ax2.errorbar(
            g,
            alpha_all,
            yerr=np.nan_to_num(err_all),
            fmt="s--",
            color="#888888",
            mfc="none",
            capsize=2,
            label=r"$\alpha$ (every shift)",
        )
    ax2.set_ylabel(r"uncertainty exponent $\alpha$")
    ax2.legend(loc="best", fontsize=8)
    if has_sbb:
        ax3 = axes[2]
        ax3.plot(g, [scalar(d, "S_bb") for _, d in st], "o-", color="#2b5fb4", label=r"$S_{bb}$")
        ax3.plot(g, [scalar(d, "S_b") for _, d in st], "s--", color="#888888", label=r"$S_b$")
        ax3.axhline(np.log(2.0), color="k", lw=0.8, ls=":", label=r"$\ln 2$ (fractal test)")
        ax3.set_ylabel("basin entropy (nat)")
        ax3.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel(r"$\gamma$")
    for ax, tag in zip(axes, "ABC", strict=False):
        letter(ax, tag)
    return fig


def uncertainty(data, shown):
    """f(eps), the fraction of eps-uncertain points of B, log-log per gamma with the fitted power law."""
    st = _stores(data)
    fig = new_figure(6.4, 4.8)
    ax = fig.subplots()
    for (g, d), c in zip(st, _colors(len(st)), strict=True):
        eps = np.asarray(d["eps"].values, dtype=float)
        f = np.asarray(d["f_eps"].values, dtype=float)
        alpha, pref = scalar(d, "alpha"), scalar(d, "f_prefactor")
        ax.plot(eps, f, "o", color=c, ms=4, label=rf"$\gamma={g:g}$, $\alpha$ = {shown[f'alpha_{g:g}'].text}")
        if np.isfinite(alpha) and np.isfinite(pref):
            # solid over the shifts alpha was fitted on (attr fit_range), dotted beyond them
            lo, hi = d.attrs.get("fit_range", (eps.min(), eps.max()))
            inside = (eps >= lo * (1 - 1e-9)) & (eps <= hi * (1 + 1e-9))
            ax.plot(eps, pref * eps**alpha, ":", color=c, lw=0.8)
            ax.plot(eps[inside], pref * eps[inside] ** alpha, "-", color=c, lw=1.2)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\varepsilon$")
    ax.set_ylabel(r"$f(\varepsilon)$ (fraction of uncertain points)")
    ax.legend(loc="lower right", fontsize=7)
    return fig


def widths(data, shown):
    """Widths of D (solid) and B (dashed) normal to W^cs versus v = theta1 - theta1' along it, per
    gamma; bins where the set leaves the grid's window are left out (marked below the curves)."""
    st = _stores(data)
    fig = new_figure(6.8, 4.8)
    ax = fig.subplots()
    for (g, d), c in zip(st, _colors(len(st)), strict=True):
        v = np.asarray(d["v"].values, dtype=float)
        for name, ls, lw in (("D", "-", 1.3), ("B", "--", 1.0)):
            w = np.asarray(d[f"width_{name}"].values, dtype=float)
            clipped = (
                np.asarray(d[f"clipped_{name}"].values, dtype=bool)
                if f"clipped_{name}" in d
                else np.zeros(v.size, bool)
            )
            ax.plot(v, np.where(clipped, np.nan, w), ls, color=c, lw=lw, label=rf"${name}$, $\gamma={g:g}$")
            if name == "D" and clipped.any():
                ax.plot(v[clipped], np.full(clipped.sum(), 0.0), "|", color=c, ms=8, mew=1.2)
    ax.set_xlim(0.2, 1.0)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel(r"$v = \theta_1-\dot\theta_1$ along $W^{cs}\cap T(H)$")
    ax.set_ylabel(r"mean width normal to $W^{cs}$ (rad, section units)")
    ax.legend(loc="upper left", fontsize=7, ncols=2)
    return fig


SPECS = [
    FigureSpec(
        name="metrics_areas_alpha",
        caption="Areas of the domain D, the basin B (with grid-convergence errors) and S^-n(D) in section "
        "coordinates (theta1, theta1'), the uncertainty exponent alpha of the boundary of B (fitted on the "
        "largest linear region of log f(eps), and on every shift; error bars with caps: least-squares "
        "standard errors; wide pale bars: the standard error and the grid-convergence error "
        "alpha_grid_err in quadrature), and the "
        "(boundary) basin entropy with the ln 2 fractal test, versus gamma.",
        needs=NEEDS,
        draw=areas_alpha,
    ),
    FigureSpec(
        name="metrics_uncertainty",
        caption="Uncertainty fraction f(eps) of B (points whose fate changes within eps) versus eps, "
        "log-log, per gamma, with the fitted power law f ~ eps^alpha: solid over the shifts it was fitted "
        "on (the largest linear region of the curve, unless metrics.alpha_fit=all), dotted beyond.",
        needs=NEEDS,
        draw=uncertainty,
        numbers=ALPHAS,
    ),
    FigureSpec(
        name="metrics_widths",
        caption="Widths of D (solid) and B (dashed) versus v = theta1 - theta1' along W^cs cap T(H), per gamma: "
        "in each bin of theta1 the set's area (section units) over the arc length of W^cs across the bin, i.e. "
        "its mean thickness normal to W^cs. Bins where the set reaches the edge of the rotated window (it "
        "leaves the window there, so the width inside is only a lower bound) are left out and marked by ticks "
        "on the axis: at large v the strip D runs out of the paper's window.",
        needs=NEEDS,
        draw=widths,
    ),
]
