"""Figures of task=design: the objective over the searched parameters and the mechanism picture of the
best design beside the passive walker.

:func:`design_figures` takes what the task found (plain rows of the evaluations, the box, the summary)
and the opened stores of the mechanism (``steps`` and ``preimage`` of the passive walker and of the
best design, with the analytic W^cs and W^cu curves computed by the task): figures only draw.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from walker.frames import to_frame

from .base import new_figure, save
from .categorical import categorical_map
from .panels import letter, set_window
from .stores import frame_of, grid_array, grid_extent, grid_window
from .style import COLOR_B, COLOR_WCS, LABEL_B, LABEL_WCS

__all__ = ["design_figures"]

SYMBOLS = {"hip_stiffness": "k", "push_off": "P", "push_off_gain": r"\kappa"}
NAMES = {"basin_share": "share of the window in B", "lifetime": "mean steps to fall"}
COLOR_WCU = "#1f4fd1"  # blue: W^cu
COLOR_PRE = "#f0b25c"  # orange: T^-1(D)


def _axis_label(name: str) -> str:
    return f"${SYMBOLS[name]}$"


def _objective_figure(rows, axes, summary):
    free = [k for k, (lo, hi) in axes.items() if hi > lo]
    kind = summary["objective"]
    title = rf"design at $\gamma={summary['gamma']:g}$: {NAMES[kind]}"
    if kind == "lifetime":
        title += rf" at $\sigma={summary['sigma']:g}$"
    val = np.array([r["objective"] for r in rows], dtype=float)
    err = np.array([r["error"] for r in rows], dtype=float)
    best = summary["best"]
    plane = [k for k in ("hip_stiffness", "push_off") if k in free]
    ncol = max(len(free) + (1 if len(plane) == 2 else 0), 1)
    fig = new_figure(3.7 * ncol, 3.5)
    axs = np.atleast_1d(fig.subplots(1, ncol))
    i = 0
    if len(plane) == 2:
        ax = axs[0]
        x = np.array([r[plane[0]] for r in rows])
        y = np.array([r[plane[1]] for r in rows])
        ok = np.isfinite(val)
        sc = ax.scatter(x[ok], y[ok], c=val[ok], cmap="viridis", s=40, edgecolors="k", linewidths=0.3)
        if (~ok).any():
            ax.scatter(x[~ok], y[~ok], marker="x", c="0.5", s=25, label="no gait")
        ax.plot(best[plane[0]], best[plane[1]], "*", color="red", ms=14, mec="k", label="best")
        fig.colorbar(sc, ax=ax, label="objective")
        ax.set_xlabel(_axis_label(plane[0]))
        ax.set_ylabel(_axis_label(plane[1]))
        ax.legend(loc="upper right", fontsize=7)
        letter(ax, "A")
        i = 1
    for k in free:
        ax = axs[i]
        x = np.array([r[k] for r in rows])
        # the profile through the best design: the other searched parameters at their best values
        on = np.array([all(r[o] == best[o] for o in free if o != k) for r in rows])
        ax.plot(x[~on], val[~on], "o", ms=3, color="0.75", label="other evaluations")
        order = np.argsort(np.where(on, x, np.inf), kind="stable")[: int(on.sum())]
        ax.errorbar(
            x[order],
            val[order],
            yerr=err[order],
            fmt="o-",
            ms=4,
            capsize=2,
            color="0.15",
            label="through the best design",
        )
        if np.isfinite(summary["passive"]):
            ax.axhline(summary["passive"], color=COLOR_B, ls="--", lw=1, label="passive walker")
        ax.plot(best[k], summary["value"], "*", color="red", ms=12, mec="k", label="best")
        ax.set_xlabel(_axis_label(k))
        ax.set_ylabel(NAMES[kind])
        ax.legend(loc="best", fontsize=6.5)
        letter(ax, "ABCD"[i])
        i += 1
    fig.suptitle(title, fontsize=10)
    return fig


def _mask_panel(ax, ds, name, color, curve, curve_color, title):
    """A store's boolean ``name`` (y, x) as one colour over its window, with an analytic curve
    ``(theta1, theta1')`` drawn in the store's frame."""
    frame = frame_of(ds)
    categorical_map(ax, grid_array(ds, name).astype(np.int16), ("white", color), extent=grid_extent(ds))
    x, y = curve if frame == "heelstrike" else to_frame(*curve, frame)
    ax.plot(x, y, color=curve_color, lw=1.3)
    set_window(ax, grid_window(ds), frame)
    ax.set_title(title, fontsize=9)


def _mechanism_figure(mech, summary):
    g = summary["gamma"]
    fig = new_figure(8.4, 7.2)
    axs = fig.subplots(2, 2)
    labels = {"passive": "passive walker", "best": summary["best_label"]}
    for j, which in enumerate(("passive", "best")):
        st, pre = mech[which]["steps"], mech[which]["preimage"]
        _mask_panel(
            axs[0, j], st, "in_basin", COLOR_B, mech["curves"]["wcs"], COLOR_WCS, f"B: {labels[which]}"
        )
        title = rf"$T^{{-1}}(D)$ on H: {labels[which]}"
        _mask_panel(axs[1, j], pre, "in_preimage", COLOR_PRE, mech["curves"]["wcu"], COLOR_WCU, title)
    for ax, let in zip(axs.ravel(), "ABCD", strict=True):
        letter(ax, let)
    axs[0, 1].legend(
        handles=[Patch(color=COLOR_B, label=LABEL_B), Line2D([], [], color=COLOR_WCS, label=LABEL_WCS)],
        loc="upper right",
        fontsize=7,
    )
    axs[1, 1].legend(
        handles=[
            Patch(color=COLOR_PRE, label=r"$T^{-1}(D)$"),
            Line2D([], [], color=COLOR_WCU, label=r"$W^{cu}\cap H$"),
        ],
        loc="upper right",
        fontsize=7,
    )
    fig.suptitle(
        rf"$\gamma={g:g}$: the basin B on T(H) (top) and $T^{{-1}}(D)$ with $W^{{cu}}$ on H (bottom)",
        fontsize=10,
    )
    return fig


def design_figures(rows, axes, summary, mech, outdir) -> list:
    """Write the design figures into ``outdir``; returns the PNG paths. ``mech`` (None: no mechanism
    figure, e.g. on level ground, where the passive walker has no basin) holds the stores."""
    tag = f"gamma{summary['gamma']:g}_{summary['objective']}"
    paths = [save(_objective_figure(rows, axes, summary), outdir, f"design_objective_{tag}")[0]]
    if mech is not None:
        paths.append(save(_mechanism_figure(mech, summary), outdir, f"design_mechanism_{tag}")[0])
    return paths
