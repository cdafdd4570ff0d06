"""walkbasin's pipeline: Hydra sweeps, dask tiles, cached and resumable zarr results.

Run it with ``python -m pipeline`` (see README); reopen results with :func:`pipeline.results.open`
or ``xarray.open_zarr``. Orchestration only: the numerics live in :mod:`walker`.
"""

from . import results
from .config import Config, ConfigError, validate
from .run import Result, Runner, stage_key, stage_path
from .stages import STAGES, Stage, Tiling

__all__ = [
    "Config",
    "ConfigError",
    "Result",
    "Runner",
    "STAGES",
    "Stage",
    "Tiling",
    "results",
    "stage_key",
    "stage_path",
    "validate",
]
