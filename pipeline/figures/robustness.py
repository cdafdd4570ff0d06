"""Robustness (task=robustness): the three-outcome map with W^cs and the minimal fatal perturbation,
the fatal push against the phase of the step, the measures against the slope on one gamma axis, and
local basin stability against the radius.

Reads ``robustness`` stores (``outcome`` on the steps grid's ``(y, x)`` with attr ``frame``;
``mfp_radius``, ``mfp_direction``, ``mfp_point``, ``mfp_theta1``/``mfp_dtheta1``, ``push_forward``,
``push_backward`` over ``phase``, ``gsn``, ``gsn_fd``, ``share_walks``(``_err``), ``lbs_probability``,
``lbs_error`` over ``radius``), ``manifolds`` stores (W^cs) and ``terrain`` stores (``mc_mean``,
``mc_sem``, ``chain_mean`` at the one spread ``robustness.sigma``). The specs depend on the run's
slopes: :func:`robustness_specs`.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from walker.frames import to_frame

from .base import FigureSpec, Need, Number, new_figure
from .categorical import categorical_map
from .panels import letter, set_window
from .stores import grid_array, grid_extent, grid_window
from .style import COLOR_ATTRACTOR, COLOR_B, COLOR_BOX, COLOR_WCS, LABEL_B, LABEL_WCS

__all__ = ["robustness_specs", "OUTCOME_COLORS"]

# -1 not on T(H), 0 keeps walking (B), 1 falls forward, 2 falls backward
OUTCOME_COLORS = ("white", COLOR_B, "#f2b134", "#5d8fd1")
OUTCOME_LABELS = ("not on T(H)", rf"keeps walking ({LABEL_B})", "falls forward", "falls backward")
COLOR_ARROW = "black"


def _colors(n):
    return [colormaps["viridis"](0.85 * i / max(n - 1, 1)) for i in range(n)]


def _outcome_image(ax, ds):
    # codes -1..2 as class indices 0..3 of OUTCOME_COLORS
    categorical_map(
        ax, grid_array(ds, "outcome").astype(np.int16) + 1, OUTCOME_COLORS, extent=grid_extent(ds)
    )
    present = set(np.unique(ds["outcome"].values).tolist())
    return [
        Patch(facecolor=c, edgecolor="0.5", lw=0.5, label=lab)
        for code, c, lab in zip((-1, 0, 1, 2), OUTCOME_COLORS, OUTCOME_LABELS, strict=True)
        if code in present
    ]


def _wcs(ax, ds, frame):
    """W^cs cap T(H) as the robustness store holds it (attr ``wcs_rule``); returns its legend handle."""
    x, y = to_frame(ds["wcs_theta1"].values, ds["wcs_dtheta1"].values, frame)
    (line,) = ax.plot(x, y, color=COLOR_WCS, lw=1.4, label=LABEL_WCS)
    return line


def _points(ax, ds, frame):
    x, y = to_frame(ds["mfp_theta1"].values, ds["mfp_dtheta1"].values, frame)
    ax.scatter(x, y, s=22, color=COLOR_ATTRACTOR, zorder=6, linewidths=0)
    return Line2D([], [], ls="none", marker="o", ms=4.7, mew=0, color=COLOR_ATTRACTOR, label="gait point(s)")


def _arrow(ax, ds, frame):
    """The minimal fatal perturbation: an arrow from its point to the boundary and the disc of that
    radius (a circle in (theta1, theta1'), drawn through the frame); returns the legend handles."""
    r = float(ds["mfp_radius"].values)
    if not np.isfinite(r):
        return []
    p, d = np.asarray(ds["mfp_point"].values), np.asarray(ds["mfp_direction"].values)
    x0, y0 = (float(np.asarray(v).ravel()[0]) for v in to_frame(p[0], p[1], frame))
    x1, y1 = (float(np.asarray(v).ravel()[0]) for v in to_frame(p[0] + r * d[0], p[1] + r * d[1], frame))
    ax.annotate(
        "",
        xy=(x1, y1),
        xytext=(x0, y0),
        arrowprops={"arrowstyle": "-|>", "color": COLOR_ARROW, "lw": 1.4, "shrinkA": 0, "shrinkB": 0},
        zorder=8,
    )
    phi = np.linspace(0, 2 * np.pi, 200)
    cx, cy = to_frame(p[0] + r * np.cos(phi), p[1] + r * np.sin(phi), frame)
    ax.plot(cx, cy, color=COLOR_ARROW, lw=0.8, ls="--", zorder=7)
    return [
        Line2D([], [], color=COLOR_ARROW, lw=1.4, marker=">", ms=5, label="minimal fatal perturbation"),
        Line2D([], [], color=COLOR_ARROW, lw=0.8, ls="--", label="disc of that radius"),
    ]


def _zoom(ds, frame):
    """The magnified window: a square around the worst point, 2.5 times the minimal fatal
    perturbation's disc (as drawn in the frame), at least a grid cell across."""
    p, r = np.asarray(ds["mfp_point"].values), float(ds["mfp_radius"].values)
    x, y = ds["x"].values, ds["y"].values
    cell = min(abs(x[1] - x[0]), abs(y[1] - y[0]))
    phi = np.linspace(0, 2 * np.pi, 64)
    rr = r if np.isfinite(r) else float(ds.attrs.get("r_max", 0.05))
    cx, cy = to_frame(p[0] + rr * np.cos(phi), p[1] + rr * np.sin(phi), frame)
    px, py = (float(np.asarray(v).ravel()[0]) for v in to_frame(p[0], p[1], frame))
    h = max(2.5 * 0.5 * float(np.ptp(cx)), cell)
    return (px - h, px + h), (py - h, py + h)


def _fan(ax, ds, frame):
    """The radial scan of the worst point: its first fatal radius in each direction, a closed curve
    (directions with none up to r_max drawn at r_max); returns the legend handles."""
    r, phi = np.asarray(ds["fan_radius"].values), np.asarray(ds["fan_phi"].values)
    if not r.size:
        return []
    p = np.asarray(ds["mfp_point"].values)
    r = np.where(np.isfinite(r), r, float(ds.attrs.get("r_max", 0.5)))
    order = np.argsort(phi)
    r, phi = np.append(r[order], r[order][0]), np.append(phi[order], phi[order][0])
    x, y = to_frame(p[0] + r * np.cos(phi), p[1] + r * np.sin(phi), frame)
    ax.plot(x, y, color="0.15", lw=0.9, ls=":", marker=".", ms=3, zorder=7)
    return [
        Line2D(
            [], [], color="0.15", lw=0.9, ls=":", marker=".", ms=3, label="first fatal radius per direction"
        )
    ]


def _map(gamma):
    rob = Need("robustness", gamma)
    numbers = {
        "mfp": Number("minimal fatal perturbation", rob, "var:mfp_radius", "rad", error="var:mfp_resolution"),
        "walks": Number(
            "share that keeps walking", rob, "var:share_walks", "1", error="var:share_walks_err", fmt=".3f"
        ),
        "wada": Number("W_3 at the finest refinement", rob, "item:wada_W_all:-1", "1", fmt=".3f"),
        "source": Number("measured from", rob, "attr:point_source", fmt="s"),
    }

    def draw(data, shown):
        ds = data[rob]
        frame = ds.attrs["frame"]
        fig = new_figure(12.0, 5.4)
        ax, ax2 = fig.subplots(1, 2)
        handles = _outcome_image(ax, ds)
        wcs = _wcs(ax, ds, frame)
        pts = _points(ax, ds, frame)
        set_window(ax, grid_window(ds), frame)
        ax.legend(handles=[*handles, wcs, pts], loc="lower left", fontsize=8, framealpha=0.9)
        ax.set_title(
            rf"$\gamma = {gamma:g}$: outcomes; keeps walking {shown['walks'].text}, "
            rf"$W_3$ = {shown['wada'].text}",
            fontsize=9,
        )
        letter(ax, "A")
        _outcome_image(ax2, ds)
        _wcs(ax2, ds, frame)
        _points(ax2, ds, frame)
        fan = _fan(ax2, ds, frame)
        arrow = _arrow(ax2, ds, frame)
        (x0, x1), (y0, y1) = _zoom(ds, frame)
        set_window(ax2, ((x0, x1), (y0, y1)), frame)
        ax2.set_aspect("equal")
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec=COLOR_BOX, lw=1.0, zorder=9))
        ax2.legend(handles=[*fan, *arrow], loc="lower left", fontsize=8, framealpha=0.9)
        ax2.set_title(
            f"minimal fatal perturbation {shown['mfp'].text}\nfrom the {shown['source'].text}",
            fontsize=9,
        )
        letter(ax2, "B")
        return fig

    caption = (
        f"Three outcomes at gamma = {gamma:g}: A, every start of the window keeps walking (B, dark red), falls "
        "forward (amber) or falls backward (blue), with W^cs cap T(H) (green) and the gait's point(s) (black); "
        "B, magnified around the point the minimal fatal perturbation is measured from (the blue box in A): "
        "the arrow is the smallest perturbation in (theta1, theta1') after which the walker falls, the "
        "dashed circle its radius, the dotted curve the first fatal radius in each direction of the radial "
        "scan (the outcome map's cells are coarser than that search)."
    )
    return FigureSpec(f"robustness_map_gamma{gamma:g}", caption, (rob,), draw, numbers)


def _push(gammas):
    needs = tuple(Need("robustness", g) for g in gammas)

    def draw(data, shown):
        fig = new_figure(10.0, 4.2)
        axes = fig.subplots(1, 2, sharey=True)
        for ax, side, let in zip(axes, ("forward", "backward"), "AB", strict=True):
            for need, g, c in zip(needs, gammas, _colors(len(gammas)), strict=True):
                ds = data[need]
                ph, v = np.asarray(ds["phase"].values), np.asarray(ds[f"push_{side}"].values)
                ok = np.isfinite(v)
                ax.errorbar(
                    ph[ok],
                    v[ok],
                    yerr=float(ds["push_resolution"].values),
                    fmt="o-",
                    color=c,
                    ms=4,
                    capsize=2,
                    label=rf"$\gamma = {g:g}$",
                )
            ax.set_yscale("log")
            ax.set_xlim(0, 1)
            ax.set_xlabel("phase of the push (fraction of the step time)")
            ax.set_title(f"{side} push", fontsize=10)
            ax.grid(alpha=0.3, which="both")
            letter(ax, let)
        axes[0].set_ylabel(r"smallest fatal $|\Delta\dot\theta_1|$ (rad / $\sqrt{l/g}$)")
        axes[0].legend(fontsize=8)
        return fig

    caption = (
        "The smallest fatal push: the change of the stance leg's rate theta1' at a phase of the step after "
        "which the walker falls (in that step or within robustness.n_max steps), A forward (the stance leg "
        "sped up) and B backward (slowed down), per slope (error bars: the bisection's bracket; phases "
        "where no push up to the search's limit was fatal are left out)."
    )
    return FigureSpec("robustness_push", caption, needs, draw)


def _gamma_axis(gammas, sigma):
    robs = tuple(Need("robustness", g) for g in gammas)
    ters = tuple(Need("terrain", g) for g in gammas)

    def draw(data, shown):
        g = np.asarray(gammas, dtype=float)
        order = np.argsort(g)
        fig = new_figure(6.4, 9.0)
        axes = fig.subplots(4, 1, sharex=True)

        def col(needs, name):
            return np.array([float(np.asarray(data[n][name].values).ravel()[0]) for n in needs])[order]

        gs = g[order]
        periods = np.array([int(data[n].attrs.get("period", 0)) for n in robs])[order]
        ax = axes[0]
        ax.plot(gs, col(robs, "gsn"), "o-", color="C0", label="linearized map")
        ax.plot(gs, col(robs, "gsn_fd"), "s", mfc="none", ms=8, color="C1", label="simulated walk")
        ax.set_ylabel("gait sensitivity norm")
        ax.legend(fontsize=8)
        for x, y, p in zip(gs, col(robs, "gsn"), periods, strict=True):
            if np.isfinite(y):
                ax.annotate(
                    f"period {p}" if p else "chaotic",
                    (x, y),
                    textcoords="offset points",
                    xytext=(4, 4),
                    fontsize=7,
                )
        ax = axes[1]
        res = col(robs, "mfp_resolution")
        ax.errorbar(
            gs, col(robs, "mfp_radius"), yerr=res, fmt="o-", capsize=3, color="C0", label="worst point"
        )
        ax.errorbar(
            gs,
            col(robs, "mfp_mean_radius"),
            yerr=res,
            fmt="s--",
            mfc="none",
            capsize=3,
            color="C2",
            label="mean over the points",
        )
        ax.set_ylabel("minimal fatal\nperturbation (rad)")
        ax.legend(fontsize=8)
        ax = axes[2]
        for name, c, lab in (
            ("walks", COLOR_B, "keeps walking (B)"),
            ("forward", "#d08f10", "falls forward"),
            ("backward", "#3f6fb5", "falls backward"),
        ):
            ax.errorbar(
                gs,
                col(robs, f"share_{name}"),
                yerr=col(robs, f"share_{name}_err"),
                fmt="o-",
                capsize=3,
                color=c,
                label=lab,
            )
        ax.set_ylabel("share of the window")
        ax.legend(fontsize=8)
        ax = axes[3]
        ax.errorbar(
            gs,
            col(ters, "mc_mean"),
            yerr=col(ters, "mc_sem"),
            fmt="o-",
            capsize=3,
            color="C0",
            label="Monte Carlo",
        )
        ax.errorbar(
            gs,
            col(ters, "chain_mean"),
            yerr=col(ters, "chain_error"),
            fmt="s",
            mfc="none",
            ms=8,
            capsize=3,
            color="C3",
            label="Markov chain",
        )
        ax.set_yscale("log")
        ax.set_ylabel("mean steps to fall\n" + rf"($\sigma = {sigma:g}$ rad)")
        ax.set_xlabel(r"slope $\gamma$ (rad)")
        ax.legend(fontsize=8)
        for ax in axes[:3]:
            ax.ticklabel_format(axis="y", useOffset=False)
        for ax, let in zip(axes, "ABCD", strict=True):
            ax.grid(alpha=0.3, which="both")
            letter(ax, let)
        if gs.size > 1:
            pad = 0.06 * (gs[-1] - gs[0])
            axes[-1].set_xlim(gs[0] - pad, gs[-1] + pad)
        return fig

    caption = (
        "The robustness measures against the slope: A, the gait sensitivity norm (linearized map, and the "
        "simulated walk as a check, labelled with the gait's period); B, the minimal fatal perturbation, from the worst point of the gait and "
        "the mean over its points (error bars: the bisection's bracket); C, the shares of the window's starts "
        "per outcome (error bars: half the share on its boundary); D, the mean steps to fall on rough "
        f"terrain with slope spread sigma = {sigma:g} (Monte Carlo with standard errors, and the Markov chain "
        "with its error estimate)."
    )
    return FigureSpec("robustness_gamma", caption, robs + ters, draw)


def _lbs(gammas):
    needs = tuple(Need("robustness", g) for g in gammas)

    def draw(data, shown):
        fig = new_figure(6.4, 4.6)
        ax = fig.subplots()
        for need, g, c in zip(needs, gammas, _colors(len(gammas)), strict=True):
            ds = data[need]
            r, p, e = (np.asarray(ds[k].values) for k in ("radius", "lbs_probability", "lbs_error"))
            ax.errorbar(r, p, yerr=e, fmt="o-", color=c, capsize=3, ms=4, label=rf"$\gamma = {g:g}$")
        ax.set_xscale("log")
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(r"radius $r$ of the disc around the gait point (rad)")
        ax.set_ylabel("local basin stability")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        return fig

    caption = (
        "Local basin stability: the probability that a start drawn uniformly from the disc of radius r around "
        "the gait's point (in (theta1, theta1')) keeps walking, per slope (Monte Carlo, error bars: standard "
        "errors)."
    )
    return FigureSpec("robustness_lbs", caption, needs, draw)


def robustness_specs(gammas, sigma) -> list[FigureSpec]:
    """The robustness figures of a run over ``gammas`` (``sigma``: the rough-terrain spread)."""
    gammas = [float(g) for g in gammas]
    out = [_gamma_axis(gammas, float(sigma)), _push(gammas), _lbs(gammas)]
    return out + [_map(g) for g in gammas]
