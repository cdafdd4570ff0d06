"""walkbasin's pipeline: Hydra sweeps, dask tiles, cached and resumable zarr results.

Run it with ``python -m pipeline`` (README); reopen results with :func:`pipeline.results.open` or
``xarray.open_zarr``. Orchestration only: the numerics live in :mod:`walker`. The sub-packages are
layers that import one way (checked by import-linter, ``pyproject.toml``)::

    config -> store -> stages -> engine -> figures, report -> tasks, results -> cli

Importing this package loads none of them; ``pipeline.results`` is the entry point for users.
"""

__all__ = ["cli", "config", "engine", "figures", "report", "results", "stages", "store", "tasks", "testing"]
