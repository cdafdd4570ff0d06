"""The spec types of the figures: what a figure reads (:class:`Need`), the numbers it shows
(:class:`Number`, read by :func:`read` and formatted by :func:`show`), the figure itself
(:class:`FigureSpec`), a new figure and saving it.

The style is :mod:`pipeline.figures.style`, reading the stores :mod:`pipeline.figures.stores`, the
categorical maps :mod:`pipeline.figures.categorical` and the panel and inset helpers
:mod:`pipeline.figures.panels`. Nothing here computes dynamics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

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
    (a variable's shape) or ``"item:NAME:INDEX"`` (one element of a variable); ``lower``/``upper``
    read the ends of its error bar the same way (or None), ``error`` its symmetric error. ``note``
    says what it is good to (its resolution), ``fmt`` how it is printed. ``missing`` says why the
    store can hold no value (NaN) and ``no_error`` why it can hold no error bar, each a short phrase
    that :func:`show` prints where the number or its error would be. :func:`read` evaluates one on a dataset;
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
    missing: str = "not in the store"
    no_error: str = "no error bar in the store"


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
    symmetric ``error`` (or None; NaN where the store holds none), ``text``, what the figure prints
    (value, error, units), and ``reason``: why the value or its error is missing (the number's
    ``missing`` or ``no_error``; None when nothing is). ``text`` never prints NaN: where the value
    or its error is missing it says ``reason`` instead."""

    value: object
    lower: object
    upper: object
    error: object
    text: str
    reason: str | None = None


def _absent(x) -> bool:
    """True for a number the store does not hold: NaN (a missing reading) or None."""
    return x is None or (isinstance(x, (float, np.floating)) and bool(np.isnan(x)))


def show(number: Number, data: dict) -> Shown:
    """:class:`Shown` of ``number`` from the opened stores ``data`` (Need -> dataset)."""
    ds = data[number.need]
    v = read(ds, number.how)
    lo = read(ds, number.lower) if number.lower else None
    hi = read(ds, number.upper) if number.upper else None
    err = read(ds, number.error) if number.error else None
    units = f" {number.units}" if number.units and number.units != "1" else ""

    def f(x):
        if _absent(x):
            return "none"
        if isinstance(x, complex):
            return format(x, number.fmt)
        return format(x, number.fmt) if isinstance(x, (int, float, np.floating, np.integer)) else str(x)

    if _absent(v):
        return Shown(v, lo, hi, err, f"none ({number.missing})", number.missing)
    if isinstance(v, list):
        text = ", ".join(f(x) for x in v) if v else "none"
        reason = number.missing if any(_absent(x) for x in v) else None
    else:
        text, reason = f(v), None
    bar_absent = (number.error and _absent(err)) or any(
        how and _absent(end) for how, end in ((number.lower, lo), (number.upper, hi))
    )
    if err is not None and not _absent(err):
        text += f" +- {f(err)}"
    if lo is not None or hi is not None:  # an end the store lacks prints as "none"
        text += f" [{f(lo) if lo is not None else f(v)}, {f(hi) if hi is not None else f(v)}]"
    if bar_absent:
        reason = number.no_error
    return Shown(v, lo, hi, err, text + units + (f" ({reason})" if reason else ""), reason)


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


PAPER_MODEL = "simplest"  # the paper's model: its figures keep the paper's titles


def model_label(datasets) -> str:
    """The model label of the stores a figure draws (their attr ``model_label``, written by the
    runner from ``walker.models.Model.label``), or ``""`` for the paper's model; the stores of one
    figure are of one model (one config)."""
    for ds in datasets:
        attrs = getattr(ds, "attrs", {})
        if attrs.get("model", PAPER_MODEL) != PAPER_MODEL:
            return str(attrs.get("model_label") or attrs["model"])
    return ""


def label_model(fig: Figure, datasets) -> str:
    """Name the model of ``datasets`` in ``fig``'s title (a suptitle) when it is not the paper's;
    returns the label (``""``: the paper's model, the figure untouched)."""
    label = model_label(datasets)
    if label:
        fig.suptitle(f"model: {label}", fontsize=9)
    return label


def new_figure(width: float = 6.4, height: float = 5.0) -> Figure:
    """A figure not managed by pyplot (garbage-collected once dropped), with constrained layout."""
    return Figure(figsize=(width, height), layout="constrained")
