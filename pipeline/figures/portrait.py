"""Paper Fig. 3: phase portrait of the stance equation around the saddle (gamma, 0), from a manifolds store.

Reads the branches of W^s and W^u (dims ``("branch", "p")``: ``branch_theta1``, ``branch_dtheta1``,
branch labels "ws+", "ws-", "wu+", "wu-", NaN-padded) and, when stored, other stance orbits (dims
``("orbit", "p")``: ``orbit_theta1``, ``orbit_dtheta1``, NaN-padded). Arrows follow the flow: theta1
grows where theta1' > 0.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from walker.paper import GAMMA_MAIN

from .base import AXIS_LABELS, FigureSpec, Need, new_figure

COLOR_WS = "#1a9b3a"
COLOR_WU = "#c0392b"


def _arrow_along(ax, x, y, color):
    """An arrowhead in the middle of the longest finite run of a curve, pointing the way the flow goes.

    Along a stance orbit theta1 grows where theta1' > 0, so the arrow follows the sign of theta1'.
    """
    ok = np.isfinite(x) & np.isfinite(y)
    best, start = (0, 0), None
    for i, flag in enumerate(np.r_[ok, False]):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    lo, hi = best
    if hi - lo < 4:
        return
    i = (lo + hi) // 2
    a, b = i - 1, i + 1
    if (x[b] - x[a]) * y[i] < 0:
        a, b = b, a
    ax.annotate(
        "", xy=(x[b], y[b]), xytext=(x[a], y[a]), arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2}
    )


def phase_portrait(data):
    """W^s (green) and W^u (red) bold, other stance orbits thin grey, the saddle marked."""
    need = Need("manifolds", GAMMA_MAIN, None)
    ds = data[need]
    gamma = float(ds.attrs.get("gamma", GAMMA_MAIN))
    fig = new_figure(7.2, 5.2)
    ax = fig.subplots()
    if "orbit_theta1" in ds:
        ot, od = (
            ds["orbit_theta1"].transpose("orbit", "p").values,
            ds["orbit_dtheta1"].transpose("orbit", "p").values,
        )
        for a, b in zip(ot, od, strict=True):
            ax.plot(a, b, color="0.6", lw=0.7)
            _arrow_along(ax, a, b, "0.5")
    bt = ds["branch_theta1"].transpose("branch", "p").values
    bd = ds["branch_dtheta1"].transpose("branch", "p").values
    names = [str(b) for b in ds["branch"].values]
    for name, a, b in zip(names, bt, bd, strict=True):
        stable = name.startswith("ws")
        color = COLOR_WS if stable else COLOR_WU
        ax.plot(a, b, color=color, lw=2.2)
        _arrow_along(ax, a, b, color)
    ax.plot([gamma], [0.0], "ko", ms=5, zorder=5)
    ax.annotate(r"$(\gamma, 0)$", (gamma, 0.0), textcoords="offset points", xytext=(8, -12), fontsize=9)
    handles = [
        Line2D([], [], color=COLOR_WS, lw=2.2, label=r"$W^s$"),
        Line2D([], [], color=COLOR_WU, lw=2.2, label=r"$W^u$"),
        Line2D([], [], color="k", marker="o", ls="none", label="saddle"),
    ]
    if "orbit_theta1" in ds:
        handles.append(Line2D([], [], color="0.6", lw=0.7, label="stance orbits"))
    allx = np.concatenate([bt.ravel(), [gamma]])
    ally = np.concatenate([bd.ravel(), [0.0]])
    ax.set_xlim(float(np.nanmin(allx)), float(np.nanmax(allx)))
    ax.set_ylim(float(np.nanmin(ally)), float(np.nanmax(ally)))
    ax.set_xlabel(AXIS_LABELS["section"][0])
    ax.set_ylabel(AXIS_LABELS["section"][1])
    ax.set_title(rf"stance phase portrait, $\gamma = {gamma:g}$", fontsize=10)
    fig.legend(handles=handles, loc="outside right upper", fontsize=9)
    return fig


SPECS = [
    FigureSpec(
        name="fig03_phase_portrait",
        caption="Fig. 3. Phase diagram (theta1, theta1') of the stance equation "
        "theta1'' = sin(theta1 - gamma) at gamma = 0.011: the saddle (gamma, 0) with its stable manifold "
        "W^s (green, into the saddle) and unstable manifold W^u (red, out of it); other stance orbits in "
        "thin grey where the manifolds store holds them.",
        needs=(Need("manifolds", GAMMA_MAIN, None),),
        draw=phase_portrait,
    ),
]
