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
from matplotlib.ticker import MaxNLocator

from .base import FigureSpec, Need, Number, new_figure
from .panels import letter
from .stores import scalar
from .style import COLOR_B, COLOR_S

METRICS_GAMMAS = (0.011, 0.016, 0.0178, 0.0187, 0.019, 0.01903)
NEEDS = tuple(Need("metrics", g, "rotated") for g in METRICS_GAMMAS)
# why a store can hold no alpha or no standard error (walker.metrics.fit_uncertainty): the fit needs
# two shifts with f > 0, and its standard error the residual of a third
ALPHA_MISSING = "no boundary of B to fit on this grid"
ALPHA_NO_ERROR = "no standard error: fitted on two shifts"
ALPHA_NOTE = (
    "least squares on the largest linear region of log f (metrics.alpha_fit); where it holds two shifts "
    "only (the store's fit_k; a grid under 48 cells a side has no others) the line leaves no residual, "
    "so there is no standard error"
)


def alpha_number(need: Need, label: str = "uncertainty exponent of B's boundary") -> Number:
    """The uncertainty exponent alpha of a metrics store, +- its standard error (the figures' and
    the report's)."""
    return Number(
        label,
        need,
        "var:alpha",
        "1",
        note=ALPHA_NOTE,
        error="var:alpha_stderr",
        fmt=".3f",
        missing=ALPHA_MISSING,
        no_error=ALPHA_NO_ERROR,
    )


ALPHAS = {
    f"alpha_{g:g}": alpha_number(n, f"uncertainty exponent of B's boundary at gamma = {g:g}")
    for g, n in zip(METRICS_GAMMAS, NEEDS, strict=True)
}


# a legend beside its axes (upper left corner just right of them), never over the curves
BESIDE = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0}


def _stores(data):
    """(gamma, dataset) pairs of the metrics stores, in increasing gamma."""
    return sorted(((float(n.gamma), data[n]) for n in NEEDS if n in data), key=lambda t: t[0])


def _colors(n):
    cmap = colormaps["plasma"]
    return [cmap(0.85 * i / max(n - 1, 1)) for i in range(n)]


def _err(d, name):
    return scalar(d, name + "_err", 0.0) if (name + "_err") in d.variables else 0.0


# Slopes from here on lie within 4e-4 of the crisis (gamma_c ~ 0.01903): on one gamma axis from
# 0.011 they would pile up at its right end, so they get a magnified axis of their own.
NEAR_CRISIS = 0.0185
ALPHA_RANGE = (0.0, 1.0)  # an uncertainty exponent lies in (0, 1]: the error bars are clipped to it


def clipped_bar(value, err, lo=ALPHA_RANGE[0], hi=ALPHA_RANGE[1]):
    """``(2, n)`` asymmetric error-bar lengths of ``value +- err`` clipped to ``[lo, hi]`` (the
    interval the fit supports inside the admissible range); NaN errors give zero-length bars."""
    value, err = np.asarray(value, dtype=float), np.nan_to_num(np.asarray(err, dtype=float))
    return np.vstack([value - np.clip(value - err, lo, hi), np.clip(value + err, lo, hi) - value])


def _gamma_axes(fig, nrows, g):
    """``(rows, 2)`` axes over gamma: far from the crisis (left) and the slopes from NEAR_CRISIS on
    (right, magnified), each row sharing y, with break marks between them; one column where all the
    slopes are on one side. Returns the array of axes."""
    near = g >= NEAR_CRISIS
    if near.all() or not near.any():
        return fig.subplots(nrows, 1, sharex=True, squeeze=False)
    axes = fig.subplots(nrows, 2, sharex="col", sharey="row", squeeze=False, width_ratios=[1.7, 1.0])
    for part, col in ((g[~near], 0), (g[near], 1)):
        pad = 0.08 * max(float(np.ptp(part)), 1e-5)
        axes[0, col].set_xlim(float(part.min()) - pad, float(part.max()) + pad)
    mark = {"transform": None, "color": "k", "lw": 0.9, "clip_on": False}
    for left, right in axes:
        left.spines["right"].set_visible(False)
        right.spines["left"].set_visible(False)
        right.tick_params(axis="y", which="both", left=False, labelleft=False)
        for ax, x in ((left, 1.0), (right, 0.0)):
            mark["transform"] = ax.transAxes
            for y in (0.0, 1.0):
                ax.plot([x - 0.015, x + 0.015], [y - 0.03, y + 0.03], **mark)
    axes[0, 1].set_title(r"near the crisis (magnified $\gamma$)", fontsize=8)
    return axes


def areas_alpha(data, shown):
    """Areas of D, B, S^-n(D) (section coordinates, with their grid-convergence errors), the
    uncertainty exponent alpha (error bars clipped to (0, 1]) and the boundary basin entropy S_bb
    versus gamma, the slopes near the crisis on a magnified axis of their own."""
    st = _stores(data)
    g = np.array([t[0] for t in st])
    has_sbb = any("S_bb" in d.variables for _, d in st)
    fig = new_figure(9.0, 8.0 if has_sbb else 6.0)
    axes = _gamma_axes(fig, 3 if has_sbb else 2, g)

    def row(i, draw):
        """``draw(ax)`` on every axes of row ``i``; returns the right-most, which holds the legend."""
        for ax in axes[i]:
            draw(ax)
        return axes[i, -1]

    def areas(ax):
        for name, mark, color, label in (
            ("area_D", "o-", "#e07070", r"$D$"),
            ("area_B", "s-", COLOR_B, r"$B$"),
        ):
            vals = [scalar(d, name) for _, d in st]
            errs = [_err(d, name) for _, d in st]
            ax.errorbar(g, vals, yerr=errs, fmt=mark, color=color, capsize=3, label=label)
        ns = sorted({int(n) for _, d in st if "area_S" in d.variables for n in d["n"].values})
        for n in [n for n in ns if n in COLOR_S]:
            vals = [float(d["area_S"].sel(n=n)) if "area_S" in d.variables else np.nan for _, d in st]
            ax.plot(g, vals, "^--", color=COLOR_S[n], ms=4, label=rf"$S^{{-{n}}}(D)$")
        ax.set_yscale("log")

    alpha = np.array([scalar(d, "alpha") for _, d in st])
    err = np.array([scalar(d, "alpha_stderr", 0.0) for _, d in st])
    grid_err = np.array([scalar(d, "alpha_grid_err", np.nan) for _, d in st])
    alpha_all = np.array([scalar(d, "alpha_all") for _, d in st])
    err_all = np.array([scalar(d, "alpha_all_stderr", 0.0) for _, d in st])

    def exponents(ax):
        if np.isfinite(grid_err).any():
            # The fit's standard error alone understates alpha's spread between independent grids
            # (docs/metrics.md: up to 0.02 where it says 0.005-0.009): the wide pale bar adds the
            # grid-convergence error in quadrature.
            total = np.hypot(np.nan_to_num(err), np.nan_to_num(grid_err))
            ax.errorbar(
                g,
                alpha,
                yerr=clipped_bar(alpha, total),
                fmt="none",
                ecolor="#c8c8c8",
                elinewidth=5,
                zorder=0,
                label=r"$\pm$ stderr $\oplus$ grid error",
            )
        ax.errorbar(
            g,
            alpha,
            yerr=clipped_bar(alpha, err),
            fmt="o-",
            color="k",
            capsize=3,
            label=r"$\alpha$ (linear region) $\pm$ stderr",
        )
        if np.isfinite(alpha_all).any():
            ax.errorbar(
                g,
                alpha_all,
                yerr=clipped_bar(alpha_all, err_all),
                fmt="s--",
                color="#888888",
                mfc="none",
                capsize=2,
                label=r"$\alpha$ (every shift)",
            )
        ax.set_ylim(ALPHA_RANGE[0], min(ALPHA_RANGE[1], ax.get_ylim()[1]))

    def entropies(ax):
        ax.plot(g, [scalar(d, "S_bb") for _, d in st], "o-", color="#2b5fb4", label=r"$S_{bb}$")
        ax.plot(g, [scalar(d, "S_b") for _, d in st], "s--", color="#888888", label=r"$S_b$")
        ax.axhline(np.log(2.0), color="k", lw=0.8, ls=":", label=r"$\ln 2$ (fractal test)")

    panels = [
        (areas, r"area in $(\theta_1, \dot\theta_1)$"),
        (exponents, "uncertainty exponent $\\alpha$\n(bars clipped to (0, 1])"),
    ]
    if has_sbb:
        panels.append((entropies, "basin entropy (nat)"))
    for i, (draw, ylabel) in enumerate(panels):
        # the legend beside the panel, never over its lines
        row(i, draw).legend(**BESIDE, fontsize=8)
        axes[i, 0].set_ylabel(ylabel)
        letter(axes[i, 0], "ABC"[i])
    for ax in axes[-1]:
        ax.set_xlabel(r"$\gamma$")
        ax.xaxis.set_major_locator(MaxNLocator(4))
    return fig


def uncertainty(data, shown):
    """f(eps), the fraction of eps-uncertain points of B, log-log per gamma with the fitted power law."""
    st = _stores(data)
    fig = new_figure(9.6, 4.8)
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
    ax.legend(**BESIDE, fontsize=7)
    return fig


def widths(data, shown):
    """Widths of D (solid) and B (dashed) normal to W^cs versus v = theta1 - theta1' along it, per
    gamma; bins where the set leaves the grid's window are left out (marked below the curves)."""
    st = _stores(data)
    fig = new_figure(8.4, 4.8)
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
    ax.legend(**BESIDE, fontsize=7)
    return fig


SPECS = [
    FigureSpec(
        name="metrics_areas_alpha",
        caption="Areas of the domain D, the basin B (with grid-convergence errors) and S^-n(D) in section "
        "coordinates (theta1, theta1'), the uncertainty exponent alpha of the boundary of B (fitted on the "
        "largest linear region of log f(eps), and on every shift; error bars with caps: least-squares "
        "standard errors, none where the fit has only two shifts; wide pale bars: the standard error and "
        "the grid-convergence error alpha_grid_err in quadrature; every bar clipped to alpha's admissible "
        "range (0, 1], the interval the fit supports), and the (boundary) basin entropy with the ln 2 "
        "fractal test, versus gamma. The slopes from 0.0185 on (0.0187, 0.019, 0.01903, within 4e-4 of "
        "the crisis) are drawn on a magnified gamma axis of their own, right of the break.",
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
