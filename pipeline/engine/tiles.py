"""Tile tasks: one ``dask.delayed`` per missing tile, each computing its tile and writing it once the
store's template is there (written meanwhile in a thread of the driving process)."""

from __future__ import annotations

import functools
import threading
import uuid

from ..stages import STAGES
from ..store import create_template, faults, write_tile

__all__ = ["run_tile", "tile_tasks", "start_template", "finish_template"]

_templates: dict[str, object] = {}  # store path -> Future of its template, written in this process
_templates_lock = threading.Lock()


def start_template(path: str, template, n_tiles: tuple[int, int]):
    """Write ``template`` into ``path`` in a thread of its own, so that the first tiles compute
    meanwhile; :func:`run_tile` in this process waits for it before writing. Returns the Future."""
    from concurrent.futures import ThreadPoolExecutor

    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="template")
    fut = pool.submit(create_template, path, template, n_tiles)
    pool.shutdown(wait=False)
    with _templates_lock:
        _templates[path] = fut
    return fut


def finish_template(path: str) -> None:
    """Wait for :func:`start_template`'s work on ``path`` (re-raising its error) and forget it."""
    with _templates_lock:
        fut = _templates.pop(path, None)
    if fut is not None:
        fut.result()


def run_tile(
    stage_name: str, cfg: dict, context, path: str, ij: tuple[int, int], window: dict
) -> tuple[int, int]:
    """One dask task: compute tile ``ij`` (``window``: dim -> slice) of a tiled stage and write it
    (data first, then its ``done`` mark), once the store's template is there."""
    faults.tile_delay()
    ds = STAGES[stage_name].tile(cfg, context, window)
    with _templates_lock:
        fut = _templates.get(path)
    if fut is not None:
        fut.result()
    write_tile(path, ds, window, ij)
    faults.after_tile()
    return ij


def tile_tasks(stage_name, cfg, context, path, tiling, order, key) -> list:
    """One ``dask.delayed`` :func:`run_tile` per tile in ``order``, named so that dask starts them in
    that order: among independent tasks dask's ordering runs the greatest key first, so the first
    tile gets the greatest rank (tests/test_pipeline_runner.py checks that this holds). A fresh
    token keeps the names unique on a long-lived cluster."""
    import dask

    token = uuid.uuid4().hex[:12]
    n = len(order)
    # The arguments shared by every tile ride in a partial: dask does not walk into it (it would
    # search the whole config for dask collections once per task).
    task = dask.delayed(functools.partial(run_tile, stage_name, cfg, context, path), pure=False)
    return [
        task(ij, tiling.window(*ij), dask_key_name=f"{stage_name}-{key[:8]}-{n - 1 - rank:06d}-{token}")
        for rank, ij in enumerate(order)
    ]
