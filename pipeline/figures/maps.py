"""Beyond the paper: every S^-n(D) at once (steps taken) and the cause of each fall, from a steps store."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.patches import Patch

from walker.paper import GAMMA_MAIN

from .base import FigureSpec, Need, Number, new_figure
from .categorical import categorical_map
from .panels import draw_wcs, set_window
from .stores import fall_codes, grid_array, grid_extent, grid_window, n_max_of

FALL_COLORS = {
    0: "#9b0d0d",  # still walking at n_max
    1: "#8fbce6",  # backward
    2: "#f5a55a",  # hip reached the ground
    3: "#8cd18c",  # swing foot touched only moving away
    4: "#b9a5dd",  # no heelstrike before t_max
    5: "#9a9a9a",  # invalid start
}


# Classes of the steps map: every count up to 3, then widening ranges, then n_max (walked them all).
STEP_EDGES = (0, 1, 2, 3, 4, 6, 11, 21, 51, 101)


def step_classes(n_max: int) -> list[tuple[int, int]]:
    """``(first, last)`` steps of each colour of the steps map: 0, 1, 2, 3, 4-5, 6-10, 11-20, 21-50,
    51-100, 101..n_max-1 (those below n_max) and n_max."""
    lows = [e for e in STEP_EDGES if e < n_max] + [n_max]
    return [(a, b - 1) for a, b in zip(lows[:-1], lows[1:], strict=True)] + [(n_max, n_max)]


def steps_map(data, shown):
    """Steps taken before falling in discrete classes (every count to 3, then widening ranges, and
    n_max) so that the small counts -- the outer inverse images S^-n(D) -- are readable; 0 steps
    (outside D) is white."""
    main, man = Need("steps", GAMMA_MAIN, "rotated"), Need("manifolds", GAMMA_MAIN, None)
    ds = data[main]
    steps = grid_array(ds, "steps")
    n_max = n_max_of(ds)
    classes = step_classes(n_max)
    # each cell's class: the last class whose first count it reaches
    index = np.searchsorted([a for a, _ in classes], steps, side="right") - 1
    base = colormaps["turbo"]
    middle = [base(0.08 + 0.84 * k / max(len(classes) - 3, 1)) for k in range(len(classes) - 2)]
    fig = new_figure(7.2, 5.0)
    ax = fig.subplots()
    im = categorical_map(ax, index, ["white", *middle, "#3b0000"], extent=grid_extent(ds))
    line = draw_wcs(ax, data[man], "rotated")
    set_window(ax, grid_window(ds), "rotated")
    cb = fig.colorbar(im, ax=ax, ticks=np.arange(len(classes)), spacing="uniform")
    cb.ax.set_yticklabels([str(a) if a == b else f"{a}-{b}" for a, b in classes], fontsize=8)
    cb.set_label(rf"steps before falling (capped at $n_{{max}}={n_max}$); $S^{{-n}}(D)$ = steps $\geq n+1$")
    ax.legend(handles=[line], loc="lower left", fontsize=9)
    ax.set_title(rf"$\gamma = {shown['gamma'].text.replace(' rad', '')}$", fontsize=10)
    return fig


def fall_map(data, shown):
    """Categorical map of the fall cause codes, legend from the store's ``fall_codes`` attrs."""
    main = Need("steps", GAMMA_MAIN, "rotated")
    ds = data[main]
    fall = grid_array(ds, "fall").astype(int)
    meanings = fall_codes(ds)
    codes = sorted(set(meanings) | set(np.unique(fall).tolist()))
    index = np.searchsorted(codes, fall)  # codes holds every code present, sorted
    fig = new_figure(7.0, 6.2)
    ax = fig.subplots()
    categorical_map(ax, index, [FALL_COLORS.get(c, "#444444") for c in codes], extent=grid_extent(ds))
    set_window(ax, grid_window(ds), "rotated")
    n_max = n_max_of(ds)
    handles = []
    present = set(np.unique(fall).tolist())
    for c in codes:
        text = meanings.get(c, "unknown code")
        if c == 0:
            text = f"still walking after n_max = {n_max} steps"
        if c not in present:
            text += " (none here)"
        handles.append(Patch(facecolor=FALL_COLORS.get(c, "#444444"), label=f"{c}: {text}"))
    fig.legend(handles=handles, loc="outside lower center", fontsize=7.5, ncols=1, frameon=False)
    ax.set_title(rf"cause of the fall, $\gamma = {shown['gamma'].text.replace(' rad', '')}$", fontsize=10)
    return fig


SPECS = [
    FigureSpec(
        name="extra_steps_map",
        caption="Beyond the paper: steps taken before falling at gamma = 0.011 in the rotated frame, in "
        "discrete classes (each count from 1 to 3, then 4-5, 6-10, 11-20, 21-50, 51-100, up to n_max - 1, and "
        "n_max: walked them all) so that the thin outer bands S^-n(D) of small n are readable; every nested "
        "S^-n(D) is the set of classes from n + 1 on; W^cs cap T(H) in green.",
        needs=(Need("steps", GAMMA_MAIN, "rotated"), Need("manifolds", GAMMA_MAIN, None)),
        draw=steps_map,
        numbers={
            "gamma": Number("slope gamma", Need("steps", GAMMA_MAIN, "rotated"), "attr:gamma", "rad", fmt="g")
        },
    ),
    FigureSpec(
        name="extra_fall_causes",
        caption="Beyond the paper: why each start falls at gamma = 0.011 (fall cause codes of the steps "
        "store, meanings from its fall_codes attribute); code 0 is still walking after n_max steps.",
        needs=(Need("steps", GAMMA_MAIN, "rotated"),),
        draw=fall_map,
        numbers={
            "gamma": Number("slope gamma", Need("steps", GAMMA_MAIN, "rotated"), "attr:gamma", "rad", fmt="g")
        },
    ),
]
