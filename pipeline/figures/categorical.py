"""Categorical maps: a grid of class indices drawn cell by cell, one colour per class.

:func:`categorical_map` is the one drawing of such a map (D, B and S^-n(D) as nested regions, the
classes of the steps map, the fall causes, B on Fig. 13's local grid); :func:`draw_regions` and
:func:`steps_layers` build the nested regions of a steps store on it.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.patches import Patch

from .stores import grid_array, grid_extent, n_max_of
from .style import COLOR_B, COLOR_D, COLOR_S, COLOR_S_OTHER, LABEL_B, LABEL_D, label_preimage


def categorical_map(ax, index, colors, *, extent=None, mesh=None):
    """Draw the class indices ``index`` (a ``(y, x)`` integer array, values ``0 .. len(colors) - 1``)
    on ``ax``, each cell in ``colors[index]``, exactly (no interpolation between cells).

    The cells are either a uniform grid with outer edges ``extent = (x0, x1, y0, y1)`` (an image,
    x and y increasing as :func:`~pipeline.figures.stores.grid_array` orients them) or, with
    ``mesh = (X, Y)``, the quadrilaterals of the corner arrays of shape ``(ny + 1, nx + 1)`` (a
    grid drawn in another frame). Returns the artist (``AxesImage`` or ``QuadMesh``), whose data
    are ``index`` and whose colour map maps class ``i`` to ``colors[i]`` (for a colour bar).
    Raises ``ValueError`` where an index is outside the colours or neither or both of ``extent``
    and ``mesh`` are given.
    """
    index = np.asarray(index)
    colors = list(colors)
    if (extent is None) == (mesh is None):
        raise ValueError("categorical_map needs exactly one of extent or mesh")
    if index.size and (int(index.min()) < 0 or int(index.max()) >= len(colors)):
        raise ValueError(
            f"index must be in [0, {len(colors) - 1}] (one per colour), got {index.min()}..{index.max()}"
        )
    cmap = ListedColormap(colors)
    norm = BoundaryNorm(np.arange(-0.5, len(colors)), cmap.N)
    if mesh is not None:
        return ax.pcolormesh(*mesh, index, cmap=cmap, norm=norm, shading="flat", rasterized=True)
    return ax.imshow(
        index, origin="lower", extent=extent, cmap=cmap, norm=norm, interpolation="nearest", aspect="auto"
    )


def draw_regions(ax, ds, layers, background: str = "white"):
    """Nested filled regions of a grid store on ``ax``, with legend patches.

    ``layers``: ``[(mask, colour, label), ...]`` in drawing order (later ones on top), masks as
    ``(y, x)`` bool arrays from :func:`~pipeline.figures.stores.grid_array`; a cell takes the index
    (1, 2, ...) of the last layer holding it, 0 (``background``) where none does. Returns the legend
    handles, one patch per layer.
    """
    index = np.zeros(layers[0][0].shape, dtype=np.int16)
    for i, (mask, _, _) in enumerate(layers):
        index[np.asarray(mask, dtype=bool)] = i + 1
    categorical_map(ax, index, [background] + [c for _, c, _ in layers], extent=grid_extent(ds))
    return [Patch(facecolor=c, edgecolor="none", label=lab) for _, c, lab in layers]


def steps_layers(ds, which):
    """Layers (see :func:`draw_regions`) of a steps store: ``which`` items are "D" (steps >= 1), "B"
    (``in_basin``) or an int n for S^-n(D) (steps >= n + 1). Raises ``ValueError`` where S^-n(D)
    needs more steps than the store counted (``n_max`` < n + 1)."""
    steps = grid_array(ds, "steps")
    n_max = n_max_of(ds)
    out = []
    for w in which:
        if w == "D":
            out.append((steps >= 1, COLOR_D, LABEL_D))
        elif w == "B":
            out.append((grid_array(ds, "in_basin").astype(bool), COLOR_B, LABEL_B))
        else:
            n = int(w)
            if n + 1 > n_max:
                raise ValueError(f"S^-{n}(D) needs a steps store with n_max >= {n + 1}, got {n_max}")
            out.append((steps >= n + 1, COLOR_S.get(n, COLOR_S_OTHER), label_preimage(n)))
    return out
