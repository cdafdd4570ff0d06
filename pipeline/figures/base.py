"""Shared pieces of the figures: the spec types, saving, colours and drawing helpers.

Everything here reads stored datasets and draws; nothing computes dynamics. Of walker it imports only
the frames (:mod:`walker.frames`) and the paper's windows (:mod:`walker.paper`), both numpy-free of
kernels.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from matplotlib.ticker import MaxNLocator

from walker.frames import from_frame, to_frame

# --------------------------------------------------------------------------- spec types


@dataclass(frozen=True)
class Need:
    """One input store of a figure: ``stage`` name, ``gamma`` (None for sweeps), grid preset (or None)."""

    stage: str
    gamma: float | None = None
    grid: str | None = None


@dataclass(frozen=True)
class Number:
    """A number a figure or the report shows, declared by how it is read from the store it comes
    from: ``how`` is ``"attr:NAME"`` (a root attr), ``"var:NAME"`` (a 0-d variable), ``"mean:NAME"``
    (the fraction of True of a bool variable) or ``"len:NAME"`` (the length of an attr list);
    ``"complex:NAME"`` (a complex list kept as ``NAME_real``, ``NAME_imag`` attrs), ``"shape:NAME"``
    (a variable's shape) or ``"item:NAME:INDEX"`` (one element of a variable); ``lower``/``upper`` read the ends of its error bar the same way (or None),
    ``error`` its symmetric error. ``note`` says what it
    is good to (its resolution), ``fmt`` how it is printed. :func:`read` evaluates one on a dataset;
    ``report.json`` records each with its store, so that a test can read it again."""

    label: str
    need: Need
    how: str
    units: str = ""
    lower: str | None = None
    upper: str | None = None
    note: str = ""
    fmt: str = ".4g"
    error: str | None = None  # how its symmetric error (value +- error) is read


def read(ds, how: str):
    """The value that ``how`` (see :class:`Number`) names in the dataset ``ds``: a float, int, str or
    list (NaN where it is missing)."""
    kind, _, name = how.partition(":")
    if kind == "complex":  # a complex list stored as NAME_real, NAME_imag attrs
        re_, im = ds.attrs.get(f"{name}_real", []), ds.attrs.get(f"{name}_imag", [])
        return [complex(a, b) for a, b in zip(re_, im, strict=True)]
    if kind == "item":  # "item:NAME:INDEX": one element of a 1-D variable
        var, _, index = name.rpartition(":")
        return float(np.asarray(ds[var].values).ravel()[int(index)]) if var in ds.variables else np.nan
    if kind == "shape":
        return [int(n) for n in ds[name].shape] if name in ds.variables else []
    if kind == "attr":
        v = ds.attrs.get(name, np.nan)
        return [float(x) for x in v] if isinstance(v, (list, tuple)) else v
    if kind == "var":
        return float(ds[name].values) if name in ds.variables else np.nan
    if kind == "mean":
        return float(np.asarray(ds[name].values, dtype=bool).mean()) if name in ds.variables else np.nan
    if kind == "len":
        return len(ds.attrs.get(name, []))
    raise ValueError(f"unknown number reading {how!r}")


@dataclass(frozen=True)
class Shown:
    """A :class:`Number` as read for one figure: ``value``, error-bar ends ``lower``/``upper`` and
    symmetric ``error`` (or None), and ``text``, what the figure prints (value, error, units)."""

    value: object
    lower: object
    upper: object
    error: object
    text: str


def show(number: Number, data: dict) -> Shown:
    """:class:`Shown` of ``number`` from the opened stores ``data`` (Need -> dataset)."""
    ds = data[number.need]
    v = read(ds, number.how)
    lo = read(ds, number.lower) if number.lower else None
    hi = read(ds, number.upper) if number.upper else None
    err = read(ds, number.error) if number.error else None

    def f(x):
        if isinstance(x, complex):
            return format(x, number.fmt)
        return format(x, number.fmt) if isinstance(x, (int, float, np.floating, np.integer)) else str(x)

    if isinstance(v, list):
        text = ", ".join(f(x) for x in v) if v else "none"
    else:
        text = f(v)
    if err is not None:
        text += f" +- {f(err)}"
    if lo is not None or hi is not None:
        text += f" [{f(lo) if lo is not None else f(v)}, {f(hi) if hi is not None else f(v)}]"
    if number.units and number.units != "1":
        text += f" {number.units}"
    return Shown(v, lo, hi, err, text)


@dataclass(frozen=True)
class FigureSpec:
    """A figure: file stem ``name``, ``caption``, the stores it reads (``needs``), the numbers it
    shows (``numbers``: key -> :class:`Number`) and ``draw(data, shown)``.

    ``draw`` takes a mapping from each :class:`Need` of ``needs`` to an opened ``xarray.Dataset`` and
    the mapping from each key of ``numbers`` to its :class:`Shown` (computed from those datasets, the
    same values ``report.json`` lists), and returns a :class:`matplotlib.figure.Figure`: every
    number it prints comes from ``shown``.
    """

    name: str
    caption: str
    needs: tuple[Need, ...]
    draw: Callable[[dict, dict], Figure]
    numbers: dict = field(default_factory=dict)


def save(fig: Figure, outdir, name: str, dpi: int = 170, formats=("png", "pdf")) -> list[Path]:
    """Write ``fig`` as ``<outdir>/<name>.<format>`` for each of ``formats`` (PNG at ``dpi``);
    returns the paths, in that order."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = [outdir / f"{name}.{fmt}" for fmt in formats]
    for p in paths:
        fig.savefig(p, dpi=dpi)
    return paths


def new_figure(width: float = 6.4, height: float = 5.0) -> Figure:
    """A figure not managed by pyplot (garbage-collected once dropped), with constrained layout."""
    return Figure(figsize=(width, height), layout="constrained")


# --------------------------------------------------------------------------- paper windows and labels


AXIS_LABELS = {
    "section": (r"$\theta_1$", r"$\dot\theta_1$"),
    "rotated": (r"$\theta_1+\dot\theta_1$", r"$\theta_1-\dot\theta_1$"),
    "heelstrike": (r"$\theta_1^-$", r"$\dot\theta_1^-$"),
}

LABEL_D = r"$D$"
LABEL_B = r"$B$"
LABEL_WCS = r"$W^{cs}\cap T(H)$"
LABEL_ATTRACTOR = "attractor"


def label_preimage(n: int) -> str:
    """Legend label of ``S^-n(D)``."""
    return rf"$S^{{-{n}}}(D)$"


COLOR_D = "#f6b3b3"  # light red
COLOR_B = "#9b0d0d"  # dark red
COLOR_S = {1: "#f39c32", 2: "#2b5fb4", 7: "#5b2a86"}  # orange, blue, purple
COLOR_WCS = "#1a9b3a"  # green
COLOR_ATTRACTOR = "black"
COLOR_BOX = "#1f3fbf"

# --------------------------------------------------------------------------- reading stores


def frame_of(ds) -> str:
    """The frame of a grid store (attrs ``frame``: "rotated", "section" or "heelstrike")."""
    return str(ds.attrs.get("frame", "rotated"))


def axis_values(ds):
    """1-D ``x``, ``y`` coordinates (cell centres) as float arrays."""
    x = np.asarray(ds["x"].values, dtype=float)
    y = np.asarray(ds["y"].values, dtype=float)
    return x, y


def _half(c):
    return 0.5 * abs(c[1] - c[0]) if c.size > 1 else 0.5e-3


def grid_window(ds) -> tuple[tuple[float, float], tuple[float, float]]:
    """``((x0, x1), (y0, y1))``: the window a grid store covers (outer edges of its cells)."""
    x0, x1, y0, y1 = grid_extent(ds)
    return (x0, x1), (y0, y1)


def grid_extent(ds) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)``: outer edges of the grid cells (coords are cell centres)."""
    x, y = axis_values(ds)
    hx, hy = _half(x), _half(y)
    return (float(x.min() - hx), float(x.max() + hx), float(y.min() - hy), float(y.max() + hy))


def grid_array(ds, name: str) -> np.ndarray:
    """Variable ``name`` as a ``(y, x)`` numpy array oriented with x and y increasing."""
    a = np.asarray(ds[name].transpose("y", "x").values)
    x, y = axis_values(ds)
    if x.size > 1 and x[0] > x[-1]:
        a = a[:, ::-1]
    if y.size > 1 and y[0] > y[-1]:
        a = a[::-1, :]
    return a


def n_max_of(ds) -> int:
    """Step cap of a steps store (attrs ``n_max``, else the largest stored count)."""
    if "n_max" in ds.attrs:
        return int(ds.attrs["n_max"])
    return int(np.asarray(ds["steps"].values).max())


def scalar(ds, name: str, default=np.nan) -> float:
    """A scalar stored either as a 0-d data variable or as an attribute (NaN when absent)."""
    if name in ds.variables and ds[name].ndim == 0:
        return float(ds[name].values)
    if name in ds.attrs and ds.attrs[name] is not None:
        return float(ds.attrs[name])
    return default


def attr_list(ds, name: str) -> list:
    """A list attribute, also accepted as a JSON string or a scalar."""
    v = ds.attrs.get(name, [])
    if isinstance(v, str):
        v = json.loads(v) if v.strip() else []
    if np.isscalar(v):
        v = [v]
    return [float(t) for t in v]


# --------------------------------------------------------------------------- drawing


def set_window(ax, window, frame: str) -> None:
    """Axes limits exactly ``window = ((x0, x1), (y0, y1))`` and the frame's axis labels."""
    ax.set_xlim(*window[0])
    ax.set_ylim(*window[1])
    xl, yl = AXIS_LABELS[frame]
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)


def draw_regions(ax, ds, layers, background: str = "white"):
    """Nested filled regions of a grid store on ``ax``, with legend patches.

    ``layers``: ``[(mask, colour, label), ...]`` in drawing order (later ones on top), masks as
    ``(y, x)`` bool arrays from :func:`grid_array`. Cells are drawn exactly (nearest, cell extent).
    Returns the legend handles.
    """
    shape = layers[0][0].shape
    img = np.zeros(shape, dtype=np.int16)
    for i, (mask, _, _) in enumerate(layers):
        img[np.asarray(mask, dtype=bool)] = i + 1
    cmap = ListedColormap([background] + [c for _, c, _ in layers])
    norm = BoundaryNorm(np.arange(-0.5, len(layers) + 1.0), cmap.N)
    ax.imshow(
        img,
        origin="lower",
        extent=grid_extent(ds),
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
        aspect="auto",
    )
    return [Patch(facecolor=c, edgecolor="none", label=lab) for _, c, lab in layers]


def steps_layers(ds, which):
    """Standard layers of a steps store: ``which`` items are "D", "B" or an int n for S^-n(D)."""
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
            out.append((steps >= n + 1, COLOR_S.get(n, "#555555"), label_preimage(n)))
    return out


def draw_wcs(ax, manifolds, frame: str):
    """The green W^cs cap T(H) curve (analytic) of a manifolds store; returns its legend handle."""
    if frame == "rotated" and "u" in manifolds and "v" in manifolds:
        x, y = np.asarray(manifolds["u"].values), np.asarray(manifolds["v"].values)
    else:
        x, y = to_frame(manifolds["theta1"].values, manifolds["dtheta1"].values, frame)
    (line,) = ax.plot(x, y, color=COLOR_WCS, lw=1.4, label=LABEL_WCS)
    return line


def draw_attractor(ax, attractor, frame: str):
    """The attractor samples as black dots: large for the few points of a periodic orbit, fine and
    translucent for a chaotic one (so that B stays visible under them); returns the legend handle."""
    x, y = to_frame(attractor["theta1"].values, attractor["dtheta1"].values, frame)
    ok = np.isfinite(x) & np.isfinite(y)
    distinct = np.unique(np.round(np.c_[x[ok], y[ok]], 9), axis=0).shape[0]
    periodic = distinct <= 32
    size, alpha = (28.0, 1.0) if periodic else (0.25, 0.15)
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
    return Line2D([], [], ls="none", marker="o", ms=4, color=COLOR_ATTRACTOR, label=LABEL_ATTRACTOR)


def letter(ax, text: str) -> None:
    """The panel letter (bold, upper left, outside the axes) of a multi-panel figure."""
    ax.text(
        -0.02, 1.02, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=12, fontweight="bold"
    )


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


def fall_codes(ds) -> dict[int, str]:
    """Fall-cause meanings from a steps store's attrs ``fall_codes`` (JSON or dict)."""
    raw = ds.attrs.get("fall_codes", "{}")
    codes = json.loads(raw) if isinstance(raw, str) else dict(raw)
    return {int(k): str(v) for k, v in codes.items()}
