"""What a stage is: the config it reads, the stages it needs, and one of two ways to make its store.

A **whole** stage has ``build(cfg, inputs) -> xarray.Dataset``: small results computed in one call
and published at once. A **tiled** stage has ``template(cfg) -> Tiling`` (coords, attrs, lazy data
variables chunked by tile) and ``tile(cfg, inputs, window) -> xarray.Dataset`` (the data variables
of one tile): the runner writes the template, then runs one dask task per missing tile.

``cfg`` is the plain-dict config, ``inputs`` maps each label of :meth:`Stage.inputs` (by default
the names in ``needs``) to the path of its complete store (paths, not datasets, so that tile
tasks can be shipped to dask workers).

For developers: a new stage is one module defining ``STAGE = Stage(...)`` plus one line in
``stages/__init__.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["Stage", "Tiling"]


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
    build: Callable | None = None
    template: Callable | None = None
    tile: Callable | None = None
    available: Callable[[], bool] = field(default=lambda: True)
    extra_inputs: Callable[[dict], dict] | None = None
    summary: Callable | None = None  # ds -> dict, written as JSON next to the store
    applies: Callable[[dict], bool] = field(default=lambda cfg: True)  # e.g. only at one gamma
    # (cfg, inputs, window) -> relative cost of a tile (any unit); the runner starts costly tiles
    # first, so that the last tiles to finish are short ones (largest-first balances the cores)
    tile_cost: Callable | None = None
    # other modules whose code computes the stage's numbers: their text enters the code version
    code_files: tuple[str, ...] = ()

    @property
    def sources(self) -> tuple[str, ...]:
        """The files of the stage's code version (``cache.code_version(*sources)``)."""
        return (self.module_file, *self.code_files)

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
