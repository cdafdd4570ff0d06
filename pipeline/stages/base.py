"""What a stage is: the config it reads, the stages it needs, and one of two ways to make its store.

A **whole** stage has ``build(cfg, inputs) -> xarray.Dataset``: small results computed in one call
and published at once. A **tiled** stage has ``template(cfg, context) -> Tiling`` (coords, attrs,
lazy data variables chunked by tile) and ``tile(cfg, context, window) -> xarray.Dataset`` (the data
variables of one tile): the runner writes the template, then runs one dask task per missing tile.

``cfg`` is the plain-dict config; ``inputs`` maps each label of :meth:`Stage.inputs` (by default the
names in ``needs``) to the opened ``xarray.Dataset`` of its complete store. A tiled stage's
``prepare(cfg, inputs) -> context`` runs once per stage run, in the process that drives it, and its
result (small and picklable: it travels to dask workers) is handed to ``template``, ``tile`` and
``tile_cost``; tiles never open stores themselves.

For developers: a new stage is one module defining ``STAGE = Stage(...)`` plus one line in
``stages/__init__.py``; keep it wiring over tested :mod:`walker` functions (under 150 lines).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Stage", "Tiling", "json_float", "scalar_summary", "var", "pad_rows"]


@dataclass(frozen=True)
class Tiling:
    """A tiled store's template: ``dataset`` (coords numpy, data variables lazy), tiled dims and tile size."""

    dataset: object
    dims: tuple[str, str]
    chunk: tuple[int, int]

    @property
    def n_tiles(self) -> tuple[int, int]:
        ny, nx = (self.dataset.sizes[d] for d in self.dims)
        return ny // self.chunk[0], nx // self.chunk[1]

    def window(self, i: int, j: int) -> dict:
        """Region (dim -> slice) of tile ``(i, j)``."""
        (dy, dx), (cy, cx) = self.dims, self.chunk
        return {dy: slice(i * cy, (i + 1) * cy), dx: slice(j * cx, (j + 1) * cx)}


@dataclass(frozen=True)
class Stage:
    """One artifact kind. ``reads``: dotted config keys it depends on (they enter its cache key);
    ``needs``: names of the stages whose stores it reads; ``per_gamma``: one store per gamma."""

    name: str
    module_file: str
    reads: tuple[str, ...]
    needs: tuple[str, ...] = ()
    per_gamma: bool = True
    build: Callable | None = None  # (cfg, inputs) -> Dataset
    prepare: Callable | None = None  # (cfg, inputs) -> context of a tiled stage
    template: Callable | None = None  # (cfg, context) -> Tiling
    tile: Callable | None = None  # (cfg, context, window) -> Dataset
    extra_inputs: Callable[[dict], dict] | None = None
    summary: Callable | None = None  # ds -> dict, written as JSON next to the store
    applies: Callable[[dict], bool] = field(default=lambda cfg: True)  # e.g. only at one gamma
    # (cfg, context, window) -> relative cost of a tile (any unit); the runner starts costly tiles
    # first, so that the last tiles to finish are short ones (largest-first balances the cores)
    tile_cost: Callable | None = None

    @property
    def module(self) -> str:
        """The dotted name of the stage's module: its code version is that of the walker and pipeline
        modules it imports (:func:`pipeline.store.code.code_version`)."""
        from ..store.code import module_name

        return module_name(self.module_file)

    def inputs(self, cfg: dict) -> dict:
        """Input stores: label -> (stage name, config). By default each of ``needs`` under ``cfg``;
        ``extra_inputs(cfg)`` adds stores under other configs (e.g. steps at several gammas)."""
        out = {name: (name, cfg) for name in self.needs}
        if self.extra_inputs is not None:
            out.update(self.extra_inputs(cfg))
        return out

    @property
    def tiled(self) -> bool:
        return self.template is not None


def json_float(v) -> float | None:
    """``v`` as a float for JSON, None where it is not finite (JSON has no NaN)."""
    v = float(v)
    return v if math.isfinite(v) else None


def scalar_summary(ds, attrs=()) -> dict:
    """A store's summary for the JSON file next to it: ``gamma``, every 0-d data variable, and the
    attrs named in ``attrs`` (those present)."""
    out = {"gamma": float(ds.attrs.get("gamma", math.nan))}
    for name, var in ds.data_vars.items():
        if var.ndim == 0:
            val = var.values.item()
            out[name] = bool(val) if isinstance(val, bool) else json_float(val)
    out.update({k: ds.attrs.get(k) for k in attrs if k in ds.attrs})
    return out


def var(dims, values, units: str, long_name: str) -> tuple:
    """An xarray variable tuple with the ``units`` and ``long_name`` every variable carries."""
    return (dims, values, {"units": units, "long_name": long_name})


def pad_rows(rows, width: int) -> np.ndarray:
    """Rows of unequal length as one NaN-padded ``(len(rows), width)`` array."""
    out = np.full((len(rows), width), np.nan)
    for k, r in enumerate(rows):
        out[k, : len(r)] = r
    return out
