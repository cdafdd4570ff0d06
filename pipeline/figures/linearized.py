"""Paper Figs. 9-12: T^-1(D) in heelstrike coordinates and the linearized analysis of U^-1 along PQ.

Reads a ``preimage`` store (dims ``("y", "x")``, x = theta1-, y = theta1'-, ``in_preimage``) and a
``linearized`` store: one dim (``c2`` or ``sample``) along PQ with ``C1``, ``C2``, ``delta``, ``phi``,
``K``, ``theta1_start``, ``dtheta1_start`` (P'Q' = U^-1(PQ) on T(H)), ``d``, ``ratio``, ``theta1_h``,
``dtheta1_h`` (the point of PQ in H).
"""

from __future__ import annotations

import numpy as np

from walker.paper import GAMMA_MAIN

from .base import FigureSpec, Need, Number, new_figure
from .categorical import draw_regions
from .panels import letter
from .stores import grid_array, grid_extent
from .style import AXIS_LABELS, COLOR_D

LIN = Need("linearized", GAMMA_MAIN, None)
PRE = Need("preimage", GAMMA_MAIN, "preimage")
GAMMA_LIN = Number("slope gamma", LIN, "attr:gamma", "rad", fmt="g")
GAMMA_PRE = Number("slope gamma", PRE, "attr:gamma", "rad", fmt="g")
COLOR_PRE = COLOR_D  # T^-1(D) in D's colour
COLOR_PQ = "#1f3fbf"
COLOR_IMG = "#9b0d0d"


def _along_pq(ds):
    """The linearized variables as numpy arrays sorted by C2 (P = smallest C2, nearest E^cu).

    Past the fold of the linearized solution (``on_branch`` False, C2 below ~0.005) the smallest root
    belongs to another branch; as in the paper ("C2 does not begin at 0 ... due to a singularity")
    those points are dropped (NaN) from everything but the segment PQ itself."""
    c2 = np.asarray(ds["C2"].values, dtype=float)
    order = np.argsort(c2)
    names = (
        "C1",
        "C2",
        "delta",
        "phi",
        "K",
        "theta1_start",
        "dtheta1_start",
        "d",
        "ratio",
        "theta1_h",
        "dtheta1_h",
    )
    out = {n: np.asarray(ds[n].values, dtype=float)[order] for n in names if n in ds.variables}
    if "on_branch" in ds.variables:
        off = ~np.asarray(ds["on_branch"].values, dtype=bool)[order]
        for n in out:
            if n not in ("theta1_h", "dtheta1_h"):
                out[n][off] = np.nan
    return out


def _label_ends(ax, x, y, tags, color):
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    for (px, py), tag in zip(((x[0], y[0]), (x[-1], y[-1])), tags, strict=True):
        ax.plot([px], [py], "o", color=color, ms=4, zorder=6)
        ax.annotate(tag, (px, py), textcoords="offset points", xytext=(6, 4), fontsize=10, color=color)


def t_inverse_d(data, shown):
    """T^-1(D) (filled) in (theta1-, theta1'-) with the segment PQ."""
    pre, lin = data[PRE], _along_pq(data[LIN])
    fig = new_figure(6.0, 5.0)
    ax = fig.subplots()
    handles = draw_regions(
        ax, pre, [(grid_array(pre, "in_preimage").astype(bool), COLOR_PRE, r"$T^{-1}(D)$")]
    )
    (line,) = ax.plot(lin["theta1_h"], lin["dtheta1_h"], color=COLOR_PQ, lw=2, label="PQ")
    _label_ends(ax, lin["theta1_h"], lin["dtheta1_h"], ("P", "Q"), COLOR_PQ)
    x0, x1, y0, y1 = grid_extent(pre)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel(AXIS_LABELS["heelstrike"][0])
    ax.set_ylabel(AXIS_LABELS["heelstrike"][1])
    ax.legend(handles=handles + [line], loc="upper left", fontsize=9)
    ny, nx = pre["in_preimage"].shape
    ax.set_title(
        rf"$T^{{-1}}(D)$ in heelstrike coordinates, $\gamma = {shown['gamma'].text.replace(' rad', '')}$ "
        f"({nx} x {ny} grid)",
        fontsize=10,
    )
    return fig


def pq_and_image(data, shown):
    """PQ in H and P'Q' = U^-1(PQ) on T(H), with E^cs and E^cu of the saddle (gamma, 0)."""
    ds = data[LIN]
    lin = _along_pq(ds)
    gamma = float(shown["gamma"].value)
    fig = new_figure(6.2, 5.2)
    ax = fig.subplots()
    # limits: PQ, the saddle and the part of P'Q' inside the section window (theta1 in [0, 1],
    # theta1' in [-1, 0.1]); near the singularity (small C2) the linearized image runs far off.
    ts, ds_ = lin["theta1_start"], lin["dtheta1_start"]
    inside = np.isfinite(ts) & np.isfinite(ds_) & (ts >= 0) & (ts <= 1) & (ds_ >= -1) & (ds_ <= 0.1)
    xs = np.concatenate([lin["theta1_h"], ts[inside], [gamma]])
    ys = np.concatenate([lin["dtheta1_h"], ds_[inside], [0.0]])
    ok = np.isfinite(xs) & np.isfinite(ys)
    xs, ys = xs[ok], ys[ok]
    pad = 0.08 * max(np.ptp(xs), np.ptp(ys), 1e-3)
    xlim = (float(xs.min() - pad), float(xs.max() + pad))
    ylim = (float(ys.min() - pad), float(ys.max() + pad))
    t = np.array(xlim)
    ax.plot(
        t, -(t - gamma), color="#1a9b3a", lw=1.2, ls="--", label=r"$E^{cs}$: $\theta_1-\gamma=-\dot\theta_1$"
    )
    ax.plot(t, t - gamma, color="#c0392b", lw=1.2, ls="--", label=r"$E^{cu}$: $\theta_1-\gamma=\dot\theta_1$")
    ax.plot(lin["theta1_h"], lin["dtheta1_h"], color=COLOR_PQ, lw=2, label=r"PQ $\subset T^{-1}(D)$")
    ax.plot(ts, ds_, color=COLOR_IMG, lw=2, marker="o", ms=2.5, label=r"P'Q' $= U^{-1}$(PQ)")
    _label_ends(ax, lin["theta1_h"], lin["dtheta1_h"], ("P", "Q"), COLOR_PQ)
    _label_ends(ax, lin["theta1_start"], lin["dtheta1_start"], ("P'", "Q'"), COLOR_IMG)
    ax.plot([gamma], [0.0], "ko", ms=4, label=r"saddle $(\gamma, 0)$")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel(AXIS_LABELS["section"][0])
    ax.set_ylabel(AXIS_LABELS["section"][1])
    ax.legend(loc="best", fontsize=8)
    ax.set_title(
        rf"$U^{{-1}}$ of the segment PQ (linearized flow), $\gamma = {shown['gamma'].text.replace(' rad', '')}$",
        fontsize=10,
    )
    return fig


def d_vs_c2(data, shown):
    """d, the distance of Theta(-Delta) from E^cu, versus C2."""
    lin = _along_pq(data[LIN])
    fig = new_figure(6.0, 4.4)
    ax = fig.subplots()
    ax.plot(lin["C2"], lin["d"], color="k", lw=1.4, marker="o", ms=2.5, label=r"$d$")
    ax.set_xlabel(r"$C_2$")
    ax.set_ylabel(r"$d$")
    ax.set_xlim(float(np.nanmin(lin["C2"])), float(np.nanmax(lin["C2"])))
    ax.legend(loc="upper left", fontsize=9)
    ax.grid(alpha=0.3)
    return fig


def vs_c2(data, shown):
    """Four panels versus C2: the ratio -theta1'(-Delta)/(theta1(-Delta)+gamma/3), Delta, phi, K."""
    lin = _along_pq(data[LIN])
    fig = new_figure(9.0, 6.6)
    axes = fig.subplots(2, 2, sharex=True).ravel()
    rows = [
        ("ratio", r"$-\dot\theta_1(-\Delta)\,/\,(\theta_1(-\Delta)+\gamma/3)$", "A"),
        ("delta", r"$\Delta$", "B"),
        ("phi", r"$\phi$", "C"),
        ("K", r"$K$", "D"),
    ]
    for ax, (name, ylabel, tag) in zip(axes, rows, strict=True):
        ax.plot(lin["C2"], lin[name], color="k", lw=1.3, marker="o", ms=2.5)
        ax.set_ylabel(ylabel)
        ax.set_xlabel(r"$C_2$")
        ax.set_xlim(float(np.nanmin(lin["C2"])), float(np.nanmax(lin["C2"])))
        letter(ax, tag)
        ax.grid(alpha=0.3)
    axes[2].axhline(np.pi, color="0.4", lw=0.8, ls=":")
    axes[2].annotate(r"$\pi$", (axes[2].get_xlim()[1], np.pi), ha="right", va="bottom", fontsize=9)
    return fig


SPECS = [
    FigureSpec(
        name="fig09_T_inverse_D",
        caption="Fig. 9. T^-1(D) in heelstrike coordinates (theta1-, theta1'-) for gamma = 0.011: thin and "
        "curved; the segment PQ inside it is the one used for the linearized analysis. PQ is the paper's line "
        "y = 0.86 x - 0.037, -0.364 < x < -0.199, read with its symbols swapped (x = theta1'+, y = theta1-: "
        "walker.linearized.segment_pq's reading 'swapped'; the literal reading contradicts the paper's own "
        "C1, C2 ranges, see docs/numerics.md).",
        needs=(PRE, LIN),
        draw=t_inverse_d,
        numbers={"gamma": GAMMA_PRE},
    ),
    FigureSpec(
        name="fig10_PQ_and_image",
        caption="Fig. 10. The segment PQ in H and its image P'Q' = U^-1(PQ) on T(H) under the backward "
        "linearized flow, with the eigenlines E^cs and E^cu of the saddle (gamma, 0); the axes show the "
        "section window, so image points beyond it (near the singularity at small C2) run off the panel.",
        needs=(LIN,),
        draw=pq_and_image,
        numbers={"gamma": GAMMA_LIN},
    ),
    FigureSpec(
        name="fig11_d_vs_C2",
        caption="Fig. 11. d (distance between Theta(-Delta) and E^cu) versus C2 along PQ: convex, so "
        "T^-1(D) is deformed non-uniformly by U^-1 and S^-1(D) is V-shaped.",
        needs=(LIN,),
        draw=d_vs_c2,
        numbers={"gamma": GAMMA_LIN},
    ),
    FigureSpec(
        name="fig12_linearized_vs_C2",
        caption="Fig. 12. Along PQ versus C2: (A) -theta1'(-Delta)/(theta1(-Delta) + gamma/3), (B) Delta, "
        "(C) phi, (D) K; K is convex with its minimum where phi is about pi.",
        needs=(LIN,),
        draw=vs_c2,
        numbers={"gamma": GAMMA_LIN},
    ),
]
