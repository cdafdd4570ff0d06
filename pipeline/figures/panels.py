"""Panel and inset helpers: a panel's window and labels, its letter, the W^cs curve and the attractor
on it, the box of a magnified panel and that panel, and a scale bar for an inset."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from matplotlib.ticker import MaxNLocator

from walker.frames import from_frame, to_frame

from .categorical import draw_regions
from .stores import frame_of, grid_extent
from .style import (
    ATTRACTOR_CHAOTIC,
    ATTRACTOR_PERIODIC,
    AXIS_LABELS,
    COLOR_ATTRACTOR,
    COLOR_BOX,
    COLOR_WCS,
    LABEL_ATTRACTOR,
    LABEL_WCS,
    PERIODIC_MAX_POINTS,
)


def set_window(ax, window, frame: str) -> None:
    """Axes limits exactly ``window = ((x0, x1), (y0, y1))`` and the frame's axis labels."""
    ax.set_xlim(*window[0])
    ax.set_ylim(*window[1])
    xl, yl = AXIS_LABELS[frame]
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)


def letter(ax, text: str) -> None:
    """The panel letter (bold, upper left, outside the axes) of a multi-panel figure."""
    ax.text(
        -0.02, 1.02, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=12, fontweight="bold"
    )


def draw_wcs(ax, manifolds, frame: str):
    """The green W^cs cap T(H) curve (analytic) of a manifolds store; returns its legend handle."""
    if frame == "rotated" and "u" in manifolds and "v" in manifolds:
        x, y = np.asarray(manifolds["u"].values), np.asarray(manifolds["v"].values)
    else:
        x, y = to_frame(manifolds["theta1"].values, manifolds["dtheta1"].values, frame)
    (line,) = ax.plot(x, y, color=COLOR_WCS, lw=1.4, label=LABEL_WCS)
    return line


def attractor_style(n_distinct: int) -> tuple[float, float]:
    """``(size, alpha)`` of the attractor's dots (scatter size in points^2): large and opaque for
    the few points of a periodic orbit, fine and translucent for a chaotic attractor."""
    return ATTRACTOR_PERIODIC if n_distinct <= PERIODIC_MAX_POINTS else ATTRACTOR_CHAOTIC


def dot_handle(size: float, label: str, color=COLOR_ATTRACTOR, alpha: float = 1.0, least: float = 2.0):
    """A legend handle of scatter dots of ``size`` (points^2): a marker of the same diameter
    (``sqrt(size)`` points) and opacity; dots finer than ``least`` points (a cloud of thousands,
    which reads as a solid tone) get an opaque marker ``least`` points across, so that it shows."""
    ms = math.sqrt(size)
    if ms < least:
        ms, alpha = least, 1.0
    return Line2D([], [], ls="none", marker="o", ms=ms, mew=0, color=color, alpha=alpha, label=label)


def draw_attractor(ax, attractor, frame: str):
    """The attractor samples as dots (:func:`attractor_style`); returns the legend handle, a marker
    of the dots' own size (:func:`dot_handle`)."""
    x, y = to_frame(attractor["theta1"].values, attractor["dtheta1"].values, frame)
    ok = np.isfinite(x) & np.isfinite(y)
    distinct = np.unique(np.round(np.c_[x[ok], y[ok]], 9), axis=0).shape[0]
    size, alpha = attractor_style(distinct)
    ax.scatter(
        x[ok],
        y[ok],
        s=size,
        c=COLOR_ATTRACTOR,
        marker="o",
        linewidths=0,
        alpha=alpha,
        zorder=5,
        rasterized=True,
    )
    return dot_handle(size, LABEL_ATTRACTOR, alpha=alpha)


def zoom_box(main_ax, zoom_ds, main_frame: str, color: str = COLOR_BOX):
    """Outline on ``main_ax`` of the extent of the finer zoom store (converted to the main frame)."""
    x0, x1, y0, y1 = grid_extent(zoom_ds)
    zx = np.array([x0, x1, x1, x0])
    zy = np.array([y0, y0, y1, y1])
    th, dth = from_frame(zx, zy, frame_of(zoom_ds))
    mx, my = to_frame(th, dth, main_frame)
    main_ax.add_patch(Polygon(np.c_[mx, my], closed=True, fill=False, edgecolor=color, lw=1.2, zorder=6))


def zoom_panel(zoom_ax, zoom_ds, layers, manifolds=None, color: str = COLOR_BOX):
    """The magnified panel: the zoom store's own regions, limits = its extent, framed in the box colour."""
    frame = frame_of(zoom_ds)
    draw_regions(zoom_ax, zoom_ds, layers)
    if manifolds is not None:
        draw_wcs(zoom_ax, manifolds, frame)
    x0, x1, y0, y1 = grid_extent(zoom_ds)
    set_window(zoom_ax, ((x0, x1), (y0, y1)), frame)
    zoom_ax.xaxis.set_major_locator(MaxNLocator(5))
    zoom_ax.set_title("magnified (own finer grid)", fontsize=9)
    for sp in zoom_ax.spines.values():
        sp.set_edgecolor(color)
        sp.set_linewidth(1.5)


def nice_length(span: float, fraction: float = 0.3) -> float:
    """A round length (1, 2 or 5 times a power of ten) of at most ``fraction`` of ``span`` (> 0)."""
    target = fraction * span
    p = 10.0 ** math.floor(math.log10(target))
    return max(m * p for m in (1.0, 2.0, 5.0) if m * p <= target)


def scale_bar(ax, units: str = "rad", color: str = "black", fontsize: float = 6.5) -> float:
    """A horizontal scale bar in the lower right of ``ax`` (data units along x, a round length about
    a third of the axes' width) labelled with its length and ``units``; returns the length."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    length = nice_length(abs(x1 - x0))
    right = max(x0, x1) - 0.06 * abs(x1 - x0)
    y = min(y0, y1) + 0.1 * abs(y1 - y0)
    ax.plot([right - length, right], [y, y], color=color, lw=2.0, solid_capstyle="butt", zorder=9)
    ax.annotate(
        f"{length:.3g} {units}",
        (right - 0.5 * length, y),
        textcoords="offset points",
        xytext=(0, 2),
        ha="center",
        va="bottom",
        fontsize=fontsize,
        color=color,
        zorder=9,
    )
    return length
