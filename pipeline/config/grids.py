"""Grid presets as configs, and the geometry of a grid config (thin adapters over :mod:`walker.grid`).

A grid config is the plain-dict ``grid`` section (:class:`~pipeline.config.schema.GridConf`): a
frame, its window (``u``/``v`` or ``theta1``/``dtheta1``), ``shape``, ``chunk`` and refinement.
"""

from __future__ import annotations

import copy
from functools import cache

import walker.grid as wgrid

from .keys import schema_tree
from .presets import known_grids, preset_path
from .schema import GridConf

__all__ = [
    "FIGURE_TASKS",
    "load_grid",
    "with_overrides",
    "grid_choice",
    "terrain_grid",
    "with_terrain_grid",
    "apply_grid_choice",
    "relevant_grid",
    "grid_label",
    "window",
    "axes",
    "points",
    "points_at",
]

# Tasks whose figures need grids of their own presets (sections, zooms, Fig. 7).
FIGURE_TASKS = ("figures", "paper")


def load_grid(name: str) -> dict:
    """The grid preset ``name`` merged over the schema defaults, as a plain dict (a new copy)."""
    return copy.deepcopy(_merged_grid(name))


@cache
def _merged_grid(name: str) -> dict:
    # The presets ship with the package and do not change during a run; a task asks for the same
    # few presets many times (every figure's grid, every sweep distance).
    from omegaconf import OmegaConf

    path = preset_path("grid", name)
    if not path.exists():
        raise KeyError(f"unknown grid preset {name!r}; known: {', '.join(known_grids())}")
    merged = OmegaConf.merge(OmegaConf.structured(GridConf), _preset(path))
    return OmegaConf.to_container(merged, resolve=True)


def _tiling(name: str) -> dict:
    """The ``shape`` and ``chunk`` of the grid preset ``name``: what a grid override replaces."""
    g = _merged_grid(name)
    return {"shape": list(g["shape"]), "chunk": list(g["chunk"])}


def _preset(path):
    """A preset file with its own defaults list (``defaults: [other]``) resolved."""
    from omegaconf import OmegaConf

    node = OmegaConf.load(path)
    base = [d for d in node.pop("defaults", []) if d != "_self_"]
    return OmegaConf.merge(*(_preset(preset_path("grid", b)) for b in base), node)


def with_overrides(cfg: dict, gamma: float | None = None, grid: str | None = None) -> dict:
    """A copy of the plain config with another gamma and/or grid preset.

    ``experiment.grid_override`` (a preset name) keeps each preset's frame and window but takes the
    override's ``shape`` and ``chunk``: the paper preset on tiny grids, same pictures, coarser.
    """
    out = copy.deepcopy(cfg)
    if gamma is not None:
        out["gamma"] = float(gamma)
    if grid is not None:
        out["grid"] = load_grid(grid)
        override = cfg["experiment"]["grid_override"]
        if override:
            out["grid"].update(_tiling(override))
    return out


def grid_choice(overrides) -> str | None:
    """The grid preset named on the command line (``grid=NAME`` among ``overrides``), if any."""
    names = [o.split("=", 1)[1] for o in overrides if o.split("=", 1)[0].lstrip("+") == "grid" and "=" in o]
    return names[-1] if names else None


def apply_grid_choice(cfg: dict, overrides) -> dict:
    """``cfg`` where a grid preset chosen on the command line reaches every grid: for the tasks that
    draw figures, ``grid=NAME`` with ``experiment.grid_override`` unset gives each preset the task
    computes (sections, zooms, Fig. 7) NAME's shape and chunk, as ``experiment.grid_override=NAME``
    would (``+experiment=paper grid=smoke``: the paper's figures, every grid at 32^2). With a grid
    override, the heelstrike grid of ``preimage`` takes its shape and chunk too."""
    name = grid_choice(overrides)
    if name and cfg["task"] in FIGURE_TASKS and not cfg["experiment"]["grid_override"]:
        cfg = copy.deepcopy(cfg)
        cfg["experiment"]["grid_override"] = name
    override = cfg["experiment"]["grid_override"]
    if override:  # the heelstrike grid of T^-1(D) is a grid the task computes too
        cfg = copy.deepcopy(cfg)
        cfg["preimage"].update(_tiling(override))
    return cfg


def terrain_grid(cfg: dict) -> dict:
    """The grid of the rough-terrain map: ``grid``'s frame and window at ``terrain.map_shape`` and
    ``terrain.map_chunk``, unrefined."""
    g = copy.deepcopy(cfg["grid"])
    g.update(shape=list(cfg["terrain"]["map_shape"]), chunk=list(cfg["terrain"]["map_chunk"]), refine=1)
    return g


def with_terrain_grid(cfg: dict) -> dict:
    """A copy of the plain config whose ``grid`` is :func:`terrain_grid` (a steps store of the map's
    own grid, for B beside the map)."""
    out = copy.deepcopy(cfg)
    out["grid"] = terrain_grid(cfg)
    return out


def relevant_grid(grid: dict) -> dict:
    """The grid config without the keys that do not change the grid: the window keys of the other
    frame, ``refine_margin`` and ``refine_audit`` when refinement is off (``refine == 1``), and
    ``refine_audit`` when there is no audit (0: so keys made before the key existed stay valid)."""
    unused = ("theta1", "dtheta1") if grid["frame"] == "rotated" else ("u", "v")
    if grid.get("refine", 1) == 1:
        unused += ("refine_margin", "refine_audit")
    elif not grid.get("refine_audit", 0.0):
        unused += ("refine_audit",)
    return {k: v for k, v in grid.items() if k not in unused}


def grid_label(grid: dict) -> str:
    """A grid in a few words: the name of its window, then its shape (``"section 32x32"``,
    ``"zoom_fig05b 1024x1024"``). The window is named by its frame where it is that frame's default
    window, else by the preset that has it, else ``"<frame> window"`` (one set by hand)."""
    rows, cols = grid["shape"]
    name = f"{grid['frame']} window"
    if window(grid) == window({**schema_tree()["grid"], "frame": grid["frame"]}):
        name = grid["frame"]
    else:
        for preset in known_grids():
            g = _merged_grid(preset)
            if g["frame"] == grid["frame"] and window(g) == window(grid):
                name = preset
                break
    return f"{name} {rows}x{cols}"


def window(grid: dict) -> tuple[tuple[float, float], tuple[float, float]]:
    """``((x_low, x_high), (y_low, y_high))`` of the grid in its frame."""
    if grid["frame"] == "rotated":
        return tuple(grid["u"]), tuple(grid["v"])
    return tuple(grid["theta1"]), tuple(grid["dtheta1"])


def axes(grid: dict):
    """Cell-centre axes ``(x, y)`` of a grid config (``walker.grid.axes``)."""
    return wgrid.axes(*window(grid), grid["shape"])


def points(grid: dict, window_: dict | None = None):
    """``(theta1, theta1')`` of the grid points, 2-D, inside ``window_`` (dim -> slice)."""
    return wgrid.points(grid["frame"], *window(grid), grid["shape"], window_)


def points_at(grid: dict, rows, cols):
    """``(theta1, theta1')`` at integer grid indices (``walker.grid.points_at``)."""
    return wgrid.points_at(grid["frame"], *window(grid), grid["shape"], rows, cols)
