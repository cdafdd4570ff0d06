"""Rough terrain (task=terrain): lifetimes against the slope spread, survival curves, the map of the
steps to fall over the window beside B, and the quasi-stationary density over B.

Reads ``terrain`` stores (dims ``sigma``, ``n``, ``state``: ``mc_mean``, ``mc_sem``, ``chain_mean``,
``chain_lambda2``, ``survival``, ``qsd`` with ``qsd_theta1``/``qsd_dtheta1`` and ``qsd_cell_area``),
``terrain_map`` stores (``mean_steps``, ``p_survive`` on a grid) and the ``steps`` store of the map's
own grid (Need grid ``"terrain"``). The specs depend on the run's slopes and spreads:
:func:`terrain_specs`.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from walker.frames import to_frame

from .base import FigureSpec, Need, Number, new_figure
from .categorical import draw_regions, steps_layers
from .panels import letter, set_window
from .stores import axis_values, grid_array, grid_extent, grid_window
from .style import COLOR_B, LABEL_B, LABEL_D

__all__ = ["terrain_specs"]

COLOR_B_ON_DARK = "cyan"  # B's outline over panel A's dark colours
COLOR_D_LINE = "#d45f5f"  # D's outline: D's light red, darkened to show as a line
MASS = 0.999  # the quasi-stationary density is drawn on the cells that hold this much of it


def _outline(ax, st, mask, color, ls, label):
    """The boundary of ``mask`` (a ``(y, x)`` bool array of the steps store ``st``) as a contour
    through its cell centres; returns the legend handle."""
    x, y = axis_values(st)
    ax.contour(
        np.sort(x),
        np.sort(y),
        np.asarray(mask, dtype=float),
        levels=[0.5],
        colors=color,
        linewidths=1.0,
        linestyles=ls,
    )
    return Line2D([], [], color=color, lw=1.0, ls=ls, label=label)


def _colors(n):
    return [colormaps["viridis"](0.85 * i / max(n - 1, 1)) for i in range(n)]


def _lifetimes(gammas):
    needs = tuple(Need("terrain", g) for g in gammas)

    def draw(data, shown):
        fig = new_figure(6.8, 4.8)
        ax = fig.subplots()
        for (g, need), c in zip(zip(gammas, needs, strict=True), _colors(len(gammas)), strict=True):
            ds = data[need]
            s = np.asarray(ds["sigma"].values)
            ax.errorbar(
                s,
                ds["mc_mean"].values,
                yerr=ds["mc_sem"].values,
                fmt="o-",
                color=c,
                ms=5,
                capsize=3,
                label=rf"$\gamma={g:g}$: Monte Carlo",
            )
            ax.plot(
                s * 1.03,
                ds["chain_mean"].values,
                "s",
                mfc="none",
                color=c,
                ms=7,
                label=rf"$\gamma={g:g}$: Markov chain",
            )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"slope spread $\sigma$ (rad)")
        ax.set_ylabel("mean steps to fall from the attractor")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
        return fig

    caption = (
        "Rough terrain: the mean number of steps before the walker falls, from its attractor, against the "
        "standard deviation sigma of the per-step slope (each step on its own slope N(gamma, sigma^2), "
        "truncated to (0, 0.1)), log-log: Monte Carlo (filled, with standard errors) and the cell Markov "
        "chain (open squares, drawn slightly to the right) for each slope."
    )
    return FigureSpec("terrain_lifetimes", caption, needs, draw)


def _survival(gammas):
    needs = tuple(Need("terrain", g) for g in gammas)

    def draw(data, shown):
        fig = new_figure(5.0 * len(gammas) + 1.0, 4.4)
        axes = np.atleast_1d(fig.subplots(1, len(gammas), sharey=True))
        for k, (ax, g, need) in enumerate(zip(axes, gammas, needs, strict=True)):
            ds = data[need]
            n = np.asarray(ds["n"].values)
            for i, (s, c) in enumerate(zip(ds["sigma"].values, _colors(ds.sizes["sigma"]), strict=True)):
                p = np.asarray(ds["survival"].values[i])
                ok = np.isfinite(p) & (p > 0)
                ax.plot(n[ok], p[ok], color=c, lw=1.4, label=rf"$\sigma={s:g}$")
                lo, hi = ds["survival_lower"].values[i], ds["survival_upper"].values[i]
                ax.fill_between(n[ok], lo[ok], hi[ok], color=c, alpha=0.2, lw=0)
            ax.set_yscale("log")
            ax.set_xscale("symlog", linthresh=10)
            ax.set_xlabel("steps n")
            ax.set_title(rf"$\gamma = {g:g}$", fontsize=10)
            if len(gammas) > 1:
                letter(ax, "ABCDEFGH"[k])
        axes[0].set_ylabel(r"$P(\mathrm{steps} \geq n)$ from the attractor")
        axes[0].legend(fontsize=8)
        return fig

    caption = (
        "Rough terrain: the survival curve P(steps >= n) from the attractor for each slope spread sigma "
        "(Monte Carlo, 95 % Wilson bands): after a short transient it decays geometrically, at the rate of "
        "the chain's second eigenvalue lambda2."
    )
    return FigureSpec("terrain_survival", caption, needs, draw)


def _map(gamma):
    tmap, steps = Need("terrain_map", gamma), Need("steps", gamma, "terrain")
    numbers = {
        "sigma": Number("slope spread of the map", tmap, "attr:sigma", "rad", fmt="g"),
        "walkers": Number("walkers per grid point", tmap, "attr:walkers", "1", fmt="d"),
        "survive": Number("steps of the survival probability", tmap, "attr:map_survive", "1", fmt="d"),
    }

    def draw(data, shown):
        ds, st = data[tmap], data[steps]
        fig = new_figure(12.0, 5.0)
        ax, ax2 = fig.subplots(1, 2)
        mean = grid_array(ds, "mean_steps")
        positive = mean[mean > 0]
        vmin = max(float(positive.min()), 0.5) if positive.size else 0.5
        im = ax.imshow(
            np.where(mean > 0, mean, np.nan),
            origin="lower",
            extent=grid_extent(ds),
            aspect="auto",
            norm=LogNorm(vmin=vmin, vmax=max(float(np.nanmax(mean)), vmin * 10)),
            cmap="magma_r",
            interpolation="nearest",
        )
        fig.colorbar(im, ax=ax, label="mean steps to fall")
        b_line = _outline(
            ax, st, grid_array(st, "in_basin"), COLOR_B_ON_DARK, "-", r"$B$ (deterministic basin)"
        )
        set_window(ax, grid_window(ds), ds.attrs["frame"])
        none = Patch(facecolor="white", edgecolor="0.5", lw=0.6, label="no step taken by any walker")
        ax.legend(handles=[none, b_line], loc="lower left", fontsize=8, framealpha=0.9)
        ax.set_title(
            rf"mean steps to fall, $\sigma$ = {shown['sigma'].text}, {shown['walkers'].text} walkers a point",
            fontsize=9,
        )
        letter(ax, "A")
        p = grid_array(ds, "p_survive").astype(float)
        # the probability is the picture: every cell in the colour of its P; P = 0 (every walker fell,
        # most of the window) white like the background of the other maps, named in the legend
        cmap = colormaps["viridis"].with_extremes(bad="white")
        im2 = ax2.imshow(
            np.where(p > 0, p, np.nan),
            origin="lower",
            extent=grid_extent(ds),
            aspect="auto",
            cmap=cmap,
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        fig.colorbar(im2, ax=ax2, label=f"P(at least {shown['survive'].text} steps) on rough ground")
        handles = [
            Patch(facecolor="white", edgecolor="0.5", lw=0.6, label="P = 0: every walker fell"),
            _outline(
                ax2, st, grid_array(st, "steps") >= 1, COLOR_D_LINE, "--", rf"{LABEL_D} (deterministic)"
            ),
            _outline(ax2, st, grid_array(st, "in_basin"), COLOR_B, "-", rf"{LABEL_B} (deterministic)"),
        ]
        set_window(ax2, grid_window(st), st.attrs["frame"])
        ax2.legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)
        ax2.set_title(rf"survival probability ($\gamma = {gamma:g}$), $D$ and $B$ outlined", fontsize=9)
        letter(ax2, "B")
        return fig

    caption = (
        f"Rough terrain at gamma = {gamma:g}: A, the mean steps to fall from every point of the window (log "
        "colour scale) with the deterministic basin B outlined (cyan); B, the probability of surviving "
        "terrain.map_survive steps from every point of the window (colour scale 0 to 1; white: no walker "
        "survived), with the deterministic domain D (dashed) and basin B (solid dark red) outlined -- the "
        "deterministic basin is where the walker lasts, and on rough ground only a core of it does."
    )
    return FigureSpec(f"terrain_map_gamma{gamma:g}", caption, (tmap, steps), draw, numbers)


def _qsd(gamma, k, sigma):
    ter, steps = Need("terrain", gamma), Need("steps", gamma, "terrain")
    numbers = {
        "sigma": Number("slope spread", ter, f"item:sigma:{k}", "rad", fmt="g"),
        "lambda2": Number("second eigenvalue of the chain", ter, f"item:chain_lambda2:{k}", "1", fmt=".5f"),
        "relaxation": Number("1 / (1 - lambda2)", ter, f"item:chain_relaxation:{k}", "steps", fmt=".3g"),
    }

    def draw(data, shown):
        ds, st = data[ter], data[steps]
        frame = st.attrs["frame"]
        fig = new_figure(7.2, 5.4)
        ax = fig.subplots()
        regions = draw_regions(ax, st, steps_layers(st, ("D", "B")))
        q = np.asarray(ds["qsd"].values[k])
        ok = np.isfinite(q) & (q > 0)
        x, y = to_frame(ds["qsd_theta1"].values[k][ok], ds["qsd_dtheta1"].values[k][ok], frame)
        density = q[ok] / float(ds["qsd_cell_area"].values[k])
        # the cells that carry 99.9 % of the mass, densest drawn last (the rest: the chain's far tail)
        order = np.argsort(density)[::-1]
        keep = order[: int(np.searchsorted(np.cumsum(q[ok][order]) / q[ok].sum(), MASS)) + 1][::-1]
        top = float(density.max())
        norm = LogNorm(vmin=top * 1e-3, vmax=top)
        cmap = ListedColormap(colormaps["Blues"](np.linspace(0.35, 1, 256)))
        dens = np.maximum(density[keep], norm.vmin)
        sc = ax.scatter(x[keep], y[keep], c=dens, s=3, cmap=cmap, norm=norm, linewidths=0, zorder=5)
        fig.colorbar(
            sc, ax=ax, label=f"quasi-stationary density (per unit area; cells holding {MASS:.1%} of it)"
        )
        set_window(ax, grid_window(st), frame)
        ax.legend(handles=regions, loc="upper left", fontsize=8, framealpha=0.9)  # outside D: empty
        ax.set_title(
            rf"$\gamma = {gamma:g}$, $\sigma$ = {shown['sigma'].text}: quasi-stationary density; "
            rf"$\lambda_2$ = {shown['lambda2'].text}, $1/(1-\lambda_2)$ = {shown['relaxation'].text}",
            fontsize=9,
        )
        return fig

    caption = (
        f"Rough terrain at gamma = {gamma:g}, sigma = {sigma:g}: where a walker that has not fallen yet is "
        "found after many steps -- the quasi-stationary distribution of the cell Markov chain (blue, per "
        "unit area, on the cells that hold 99.9 % of it, three decades of colour), over D (light red) and B "
        "(dark red); the surviving mass decays at the rate lambda2 per step."
    )
    return FigureSpec(f"terrain_qsd_gamma{gamma:g}", caption, (ter, steps), draw, numbers)


def terrain_specs(gammas, sigmas, map_sigma) -> list[FigureSpec]:
    """The terrain figures of a run over ``gammas`` with the spreads ``sigmas`` (the QSD drawn at the
    one nearest ``map_sigma``)."""
    gammas = [float(g) for g in gammas]
    k = int(np.argmin(np.abs(np.asarray(sigmas, dtype=float) - map_sigma)))
    out = [_lifetimes(gammas), _survival(gammas)]
    for g in gammas:
        out += [_map(g), _qsd(g, k, float(sigmas[k]))]
    return out
