"""Beyond the paper: every S^-n(D) at once (steps taken) and the cause of each fall, from a steps store."""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from walker.paper import GAMMA_MAIN, ROTATED_WINDOW

from .base import (
    FigureSpec,
    Need,
    draw_wcs,
    fall_codes,
    grid_array,
    grid_extent,
    n_max_of,
    new_figure,
    set_window,
)

FALL_COLORS = {
    0: "#9b0d0d",  # still walking at n_max
    1: "#8fbce6",  # backward
    2: "#f5a55a",  # hip reached the ground
    3: "#8cd18c",  # swing foot touched only moving away
    4: "#b9a5dd",  # no heelstrike before t_max
    5: "#9a9a9a",  # invalid start
}


def steps_map(data):
    """Steps taken before falling (0..n_max) in a discrete colormap; 0 steps (outside D) is white."""
    main, man = Need("steps", GAMMA_MAIN, "rotated"), Need("manifolds", GAMMA_MAIN, None)
    ds = data[main]
    steps = grid_array(ds, "steps")
    n_max = n_max_of(ds)
    # one colour per count; colour positions spaced like log(n) so that 1, 2, 3, ... stay distinct
    base = colormaps["turbo"]
    pos = np.log(np.arange(1, n_max + 1)) / np.log(max(n_max, 2))
    colors = ["white"] + [base(0.05 + 0.9 * p) for p in pos]
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(-0.5, n_max + 1.0), cmap.N)
    fig = new_figure(7.0, 5.0)
    ax = fig.subplots()
    im = ax.imshow(
        steps,
        origin="lower",
        extent=grid_extent(ds),
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        aspect="auto",
    )
    line = draw_wcs(ax, data[man], "rotated")
    set_window(ax, ROTATED_WINDOW, "rotated")
    ticks = np.unique(np.linspace(0, n_max, min(n_max + 1, 11)).round().astype(int))
    cb = fig.colorbar(im, ax=ax, ticks=ticks)
    cb.set_label(rf"steps before falling (capped at $n_{{max}}={n_max}$): $S^{{-n}}(D)$ = steps $\geq n+1$")
    ax.legend(handles=[line], loc="lower left", fontsize=9)
    ax.set_title(rf"$\gamma = {float(ds.attrs.get('gamma', GAMMA_MAIN)):g}$", fontsize=10)
    return fig


def fall_map(data):
    """Categorical map of the fall cause codes, legend from the store's ``fall_codes`` attrs."""
    main = Need("steps", GAMMA_MAIN, "rotated")
    ds = data[main]
    fall = grid_array(ds, "fall").astype(int)
    meanings = fall_codes(ds)
    codes = sorted(set(meanings) | set(np.unique(fall).tolist()))
    index = {c: i for i, c in enumerate(codes)}
    img = np.vectorize(index.get, otypes=[int])(fall)
    colors = [FALL_COLORS.get(c, "#444444") for c in codes]
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(-0.5, len(codes) + 0.5), cmap.N)
    fig = new_figure(7.0, 6.2)
    ax = fig.subplots()
    ax.imshow(
        img,
        origin="lower",
        extent=grid_extent(ds),
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        aspect="auto",
    )
    set_window(ax, ROTATED_WINDOW, "rotated")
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
    ax.set_title(rf"cause of the fall, $\gamma = {float(ds.attrs.get('gamma', GAMMA_MAIN)):g}$", fontsize=10)
    return fig


SPECS = [
    FigureSpec(
        name="extra_steps_map",
        caption="Beyond the paper: steps taken before falling at gamma = 0.011 (colour, capped at n_max) in "
        "the rotated frame; every nested S^-n(D) is the set coloured n + 1 or more, W^cs cap T(H) in green.",
        needs=(Need("steps", GAMMA_MAIN, "rotated"), Need("manifolds", GAMMA_MAIN, None)),
        draw=steps_map,
    ),
    FigureSpec(
        name="extra_fall_causes",
        caption="Beyond the paper: why each start falls at gamma = 0.011 (fall cause codes of the steps "
        "store, meanings from its fall_codes attribute); code 0 is still walking after n_max steps.",
        needs=(Need("steps", GAMMA_MAIN, "rotated"),),
        draw=fall_map,
    ),
]
