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

from .base import FigureSpec, Need, Number, new_figure
from .style import AXIS_LABELS

COLOR_WS = "#1a9b3a"
COLOR_WU = "#c0392b"
COLOR_GAIT = "#d4145a"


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


def _walking_motion(ax, ds):
    """The period-1 gait: its stance arc U from T(H) to H (red, with an arrow) and the jump T from H
    back to T(H) (red, dashed arrow), the two points labelled; returns the legend handle (or None)."""
    th, dth = np.asarray(ds["gait_theta1"].values), np.asarray(ds["gait_dtheta1"].values)
    post, pre = ds.attrs.get("gait_post", [np.nan] * 2), ds.attrs.get("gait_pre", [np.nan] * 2)
    if not (np.all(np.isfinite(th)) and np.all(np.isfinite(pre))):
        return None
    red = {"color": COLOR_GAIT}
    ax.plot(th, dth, lw=2.4, zorder=6, **red)
    i = th.size // 4  # a quarter of the way along: clear of the saddle's label
    ax.annotate(
        "",
        xy=(th[i + 1], dth[i + 1]),
        xytext=(th[i - 1], dth[i - 1]),
        arrowprops={"arrowstyle": "-|>", "lw": 2, **red},
    )
    ax.annotate(r"$U$", (th[i], dth[i]), textcoords="offset points", xytext=(8, 4), fontsize=13, **red)
    # T: from H back to T(H), drawn as an arc below the stance arc
    arc = {"arrowstyle": "-|>", "lw": 1.6, "ls": "--", "connectionstyle": "arc3,rad=0.35", **red}
    ax.annotate("", xy=tuple(post), xytext=tuple(pre), arrowprops=arc, zorder=6)
    low = min(post[1], pre[1]) - 0.18 * abs(post[0] - pre[0])
    ax.annotate(r"$T$", (0.5 * (post[0] + pre[0]), low), ha="center", va="top", fontsize=13, **red)
    for point in (pre, post):
        ax.plot(*point, "o", ms=6, zorder=7, **red)
    ax.annotate(
        r"on $H$", tuple(pre), textcoords="offset points", xytext=(-8, 4), ha="right", fontsize=9, **red
    )
    ax.annotate(r"on $T(H)$", tuple(post), textcoords="offset points", xytext=(8, 4), fontsize=9, **red)
    return Line2D([], [], lw=2.4, label=r"walking: $U$ then $T$ (period-1 gait)", **red)


def phase_portrait(data, shown):
    """W^s (green) and W^u (red) bold, other stance orbits thin grey, the saddle marked, and one
    walking motion: U along the gait's stance orbit from T(H) to H, T back (red arrows)."""
    need = Need("manifolds", GAMMA_MAIN, None)
    ds = data[need]
    gamma = float(shown["gamma"].value)
    fig = new_figure(7.6, 5.6)
    ax = fig.subplots()
    ax.axvspan(-2.0, 0.0, color="#eef2fa", lw=0, zorder=0)
    note = {"transform": ax.transAxes, "fontsize": 8, "color": "0.35", "va": "top"}
    ax.text(0.01, 0.99, r"$\theta_1 < 0$: heelstrikes ($H$)", **note)
    ax.text(0.99, 0.99, r"$\theta_1 > 0$: just after them ($T(H)$)", ha="right", **note)
    ot = ds["orbit_theta1"].transpose("orbit", "p").values
    od = ds["orbit_dtheta1"].transpose("orbit", "p").values
    for a, b in zip(ot, od, strict=True):
        ax.plot(a, b, color="0.6", lw=0.7)
        _arrow_along(ax, a, b, "0.5")
    bt = ds["branch_theta1"].transpose("branch", "p").values
    bd = ds["branch_dtheta1"].transpose("branch", "p").values
    names = [str(b) for b in ds["branch"].values]
    for name, a, b in zip(names, bt, bd, strict=True):
        color = COLOR_WS if name.startswith("ws") else COLOR_WU
        ax.plot(a, b, color=color, lw=2.2)
        _arrow_along(ax, a, b, color)
    ax.plot([gamma], [0.0], "ko", ms=5, zorder=5)
    ax.annotate(r"$(\gamma, 0)$", (gamma, 0.0), textcoords="offset points", xytext=(8, -12), fontsize=9)
    handles = [
        Line2D([], [], color=COLOR_WS, lw=2.2, label=r"$W^s$"),
        Line2D([], [], color=COLOR_WU, lw=2.2, label=r"$W^u$"),
        Line2D([], [], color="0.6", lw=0.7, label="other stance orbits"),
        Line2D([], [], color="k", marker="o", ls="none", label="saddle"),
    ]
    gait = _walking_motion(ax, ds)
    if gait is not None:
        handles.append(gait)
    # around the saddle, wide enough for the walking motion and the turn-back orbits
    reach = 0.75
    ax.set_xlim(gamma - reach, gamma + reach)
    ax.set_ylim(-reach, reach)
    ax.set_xlabel(AXIS_LABELS["section"][0])
    ax.set_ylabel(AXIS_LABELS["section"][1])
    ax.set_title(rf"stance phase portrait, $\gamma = {shown['gamma'].text.replace(' rad', '')}$", fontsize=10)
    fig.legend(handles=handles, loc="outside right upper", fontsize=9)
    return fig


MANIFOLDS = Need("manifolds", GAMMA_MAIN, None)
SPECS = [
    FigureSpec(
        name="fig03_phase_portrait",
        caption="Fig. 3. Phase diagram (theta1, theta1') of the stance equation theta1'' = sin(theta1 - gamma) "
        "at gamma = 0.011: the saddle (gamma, 0) with its stable manifold W^s (green, into the saddle) and "
        "unstable manifold W^u (red, out of it), other stance orbits in thin grey (energy levels around the "
        "saddle's), and one walking motion in red: from the period-1 gait's point on T(H) the map U follows "
        "its stance orbit to the heelstrike on H, and the jump T takes it back to T(H) (theta1 > 0: T(H); "
        "theta1 < 0, shaded: H).",
        needs=(MANIFOLDS,),
        draw=phase_portrait,
        numbers={"gamma": Number("slope gamma", MANIFOLDS, "attr:gamma", "rad", fmt="g")},
    ),
]
