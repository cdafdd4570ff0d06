"""Running stages: which store a (stage, config) is, the runner that makes it exist (cache check,
lock, template, tiles, completion), the tile tasks and the dask executor."""

from .executor import ClusterError, Executor
from .keys import stage_code, stage_config, stage_key, stage_path
from .runner import Result, Runner
from .tiles import run_tile, tile_tasks

__all__ = [
    "ClusterError",
    "Executor",
    "Result",
    "Runner",
    "run_tile",
    "stage_code",
    "stage_config",
    "stage_key",
    "stage_path",
    "tile_tasks",
]
