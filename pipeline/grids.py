"""Named grid presets: the files of ``conf/grid/`` (figures ask for data on a preset by name)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf

__all__ = [
    "CONF_DIR",
    "UNITS",
    "known_grids",
    "load_grid",
    "relevant_grid",
    "axes",
    "points",
    "points_at",
    "coords",
    "settings",
    "lazy",
]

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"


def known_grids() -> list[str]:
    """Names of the grid presets (``conf/grid/<name>.yaml``), sorted."""
    return sorted(p.stem for p in (CONF_DIR / "grid").glob("*.yaml"))


def load_grid(name: str) -> dict:
    """The grid preset ``name`` merged over the schema defaults, as a plain dict."""
    from .config import GridConf

    path = CONF_DIR / "grid" / f"{name}.yaml"
    if not path.exists():
        raise KeyError(f"unknown grid preset {name!r}; known: {', '.join(known_grids())}")
    merged = OmegaConf.merge(OmegaConf.structured(GridConf), OmegaConf.load(path))
    return OmegaConf.to_container(merged, resolve=True)


UNITS = {
    "theta1": ("rad", "stance angle theta1 on T(H)"),
    "dtheta1": ("rad / sqrt(l/g)", "stance rate theta1' on T(H)"),
    "u": ("rad", "u = theta1 + theta1'"),
    "v": ("rad", "v = theta1 - theta1'"),
}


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


def axes(grid: dict) -> dict:
    """Cell-centre axes of a grid config (see :func:`pipeline.config.grid_axes`)."""
    from .config import grid_axes

    return grid_axes(grid)


def points(grid: dict, window: dict | None = None):
    """``(theta1, dtheta1)`` of the grid points (2-D, rows along y) inside ``window`` (dim -> slice).

    Rotated frame: ``theta1 = (u + v)/2``, ``theta1' = (u - v)/2`` (``walker.from_rotated``).
    """
    import numpy as np

    import walker

    ax = axes(grid)
    x, y = ax["x"], ax["y"]
    if window is not None:
        x, y = x[window["x"]], y[window["y"]]
    xx, yy = np.meshgrid(x, y)
    if ax["frame"] == "rotated":
        th, dth = walker.from_rotated(xx, yy)
        return np.asarray(th, dtype=float), np.asarray(dth, dtype=float)
    return xx, yy


def points_at(grid: dict, rows, cols):
    """``(theta1, dtheta1)`` at integer grid indices ``rows`` (along y), ``cols`` (along x), arrays of
    one shape; indices outside the grid extend its lattice beyond the window (refinement halos).

    Inside the grid the values are bit-identical to :func:`points` (same arithmetic per element).
    """
    import numpy as np

    import walker

    g = grid
    n_rows, n_cols = g["shape"]
    if g["frame"] == "rotated":
        (x0, x1), (y0, y1) = g["u"], g["v"]
    else:
        (x0, x1), (y0, y1) = g["theta1"], g["dtheta1"]
    xx = x0 + (np.asarray(cols, dtype=float) + 0.5) * ((x1 - x0) / n_cols)
    yy = y0 + (np.asarray(rows, dtype=float) + 0.5) * ((y1 - y0) / n_rows)
    if g["frame"] == "rotated":
        th, dth = walker.from_rotated(xx, yy)
        return np.asarray(th, dtype=float), np.asarray(dth, dtype=float)
    return xx, yy


def coords(grid: dict) -> dict:
    """xarray coords of a grid: 1-D ``x``, ``y`` in the frame, 2-D ``theta1``, ``dtheta1``."""
    ax = axes(grid)
    th, dth = points(grid)

    def attrs(name):
        units, long_name = UNITS[name]
        return {"units": units, "long_name": long_name}

    return {
        "x": ("x", ax["x"], attrs(ax["x_name"]) | {"axis_name": ax["x_name"]}),
        "y": ("y", ax["y"], attrs(ax["y_name"]) | {"axis_name": ax["y_name"]}),
        "theta1": (("y", "x"), th, attrs("theta1")),
        "dtheta1": (("y", "x"), dth, attrs("dtheta1")),
    }


def settings(integrator: dict):
    """``walker.IntegratorSettings`` from the ``integrator`` config section."""
    import walker

    return walker.IntegratorSettings(
        order=int(integrator["order"]),
        tol=float(integrator["tol"]),
        h_max=float(integrator["h_max"]),
        t_max=float(integrator["t_max"]),
        dt_scan=float(integrator["dt_scan"]),
    )


def lazy(shape, chunk, dtype):
    """A dask placeholder of ``shape`` chunked by ``chunk``: a template variable (never computed)."""
    import dask.array as da
    import numpy as np

    shape, chunk, dtype = tuple(map(int, shape)), tuple(map(int, chunk)), np.dtype(dtype)
    # Named by what determines it (zeros of that shape, chunks and dtype), as dask's token would be:
    # dask tokenizes the unnamed array by pickling its chunk function, 2.7 ms per variable, 19 ms
    # of a steps template's 21 (at the start of every run, before any tile computes).
    name = f"walkbasin-zeros-{dtype.str}-{'x'.join(map(str, shape))}-{'x'.join(map(str, chunk))}"
    return da.zeros(shape, dtype=dtype, chunks=chunk, name=name)
