"""Making a stage's store exist: key, cache check, lock, template, missing tiles, completion.

As little logic as possible lives here; each step is one call into :mod:`pipeline.cache`,
:mod:`pipeline.store` or a stage's own functions. :func:`ensure` is the whole algorithm:

1. compute the key from what the stage reads, its inputs' keys and the code version;
2. a complete store with that key is reused ("cached");
3. otherwise, holding the store's lock: a partial store with the same key is resumed ("resumed"),
   anything else is rebuilt from a fresh template ("computed"); only tiles whose ``done`` mark is
   missing run, one dask task per tile (costly tiles first; locally, the template is written
   while the first ones compute); the store is marked complete after the last one.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from dataclasses import dataclass

import numpy as np
from omegaconf import OmegaConf

from . import cache, store
from .grids import relevant_grid
from .stages import STAGES

__all__ = [
    "Result",
    "Runner",
    "stage_config",
    "stage_key",
    "run_tile",
    "tile_tasks",
    "start_template",
    "finish_template",
    "KILL_ENV",
]

log = logging.getLogger("pipeline")

# Test hooks: SIGKILL this process after that many tiles were written (crash-safety tests); sleep
# that many seconds in every tile task (so that a test can kill a dask worker mid-run). More fault
# points: pipeline.store.KILL_AT_ENV, pipeline.store.ENOSPC_ENV.
KILL_ENV = "WALKBASIN_TEST_KILL_AFTER_TILES"
DELAY_ENV = "WALKBASIN_TEST_TILE_DELAY"
_tiles_written = 0
_tiles_lock = threading.Lock()


@dataclass(frozen=True)
class Result:
    """Where a stage's store is and how it got there (``status``: computed | resumed | cached)."""

    stage: str
    gamma: float | None
    key: str
    path: str
    status: str
    seconds: float
    tiles: int = 0


def stage_config(stage_name: str, cfg: dict) -> dict:
    """The parts of the resolved config the stage reads (they enter its key and its provenance).

    A grid keeps only its own frame's window: ``grid.theta1`` does not change a rotated grid.
    """
    sub = cache.select(cfg, STAGES[stage_name].reads)
    if isinstance(sub.get("grid"), dict):
        sub["grid"] = relevant_grid(sub["grid"])
    return sub


def stage_key(stage_name: str, cfg: dict) -> str:
    """The artifact key of ``stage_name`` under ``cfg``, computed without touching storage."""
    st = STAGES[stage_name]
    inputs = {label: stage_key(name, c) for label, (name, c) in st.inputs(cfg).items()}
    return cache.artifact_key(st.name, stage_config(st.name, cfg), inputs, cache.code_version(*st.sources))


def stage_path(stage_name: str, cfg: dict, key: str | None = None) -> str:
    """Where the store of ``stage_name`` under ``cfg`` lives (absolute for local paths)."""
    st = STAGES[stage_name]
    key = key or stage_key(stage_name, cfg)
    # Absolute, so that dask workers with another working directory write the same store.
    root = store.normalize_root(cfg["output"]["root"])
    return store.store_path(root, st.name, key, cfg["gamma"] if st.per_gamma else None)


def _maybe_die() -> None:
    global _tiles_written
    limit = os.environ.get(KILL_ENV)
    if not limit:
        return
    with _tiles_lock:
        _tiles_written += 1
        if _tiles_written >= int(limit):
            os.kill(os.getpid(), signal.SIGKILL)


_templates: dict[str, object] = {}  # store path -> Future of its template, written in this process
_templates_lock = threading.Lock()


def start_template(path: str, template, n_tiles: tuple[int, int]):
    """Write ``template`` into ``path`` in a thread of its own, so that the first tiles compute
    meanwhile; :func:`run_tile` in this process waits for it before writing. Returns the Future."""
    from concurrent.futures import ThreadPoolExecutor

    pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="template")
    fut = pool.submit(store.create_template, path, template, n_tiles)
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
    stage_name: str, cfg: dict, inputs: dict, path: str, ij: tuple[int, int], window: dict
) -> tuple[int, int]:
    """One dask task: compute tile ``ij`` (``window``: dim -> slice) of a tiled stage and write it
    (data first, then its ``done`` mark), once the store's template is there."""
    st = STAGES[stage_name]
    if os.environ.get(DELAY_ENV):
        time.sleep(float(os.environ[DELAY_ENV]))
    st_ds = st.tile(cfg, inputs, window)
    with _templates_lock:
        fut = _templates.get(path)
    if fut is not None:
        fut.result()
    store.write_tile(path, st_ds, window, ij)
    _maybe_die()
    return ij


def tile_tasks(stage_name, cfg, inputs, path, tiling, order, key) -> list:
    """One ``dask.delayed`` :func:`run_tile` per tile in ``order``, named so that dask starts them in
    that order: among independent tasks dask's ordering runs the greatest key first, so the first
    tile gets the greatest rank (tests/test_pipeline_runner.py checks that this holds). A fresh
    token keeps the names unique on a long-lived cluster."""
    import functools
    import uuid

    import dask

    token = uuid.uuid4().hex[:12]
    n = len(order)
    # The arguments shared by every tile ride in a partial: dask does not walk into it (it would
    # search the whole config for dask collections once per task).
    task = dask.delayed(functools.partial(run_tile, stage_name, cfg, inputs, path), pure=False)
    return [
        task(ij, tiling.window(*ij), dask_key_name=f"{stage_name}-{key[:8]}-{n - 1 - rank:06d}-{token}")
        for rank, ij in enumerate(order)
    ]


class Runner:
    """Ensures stores exist for (stage, config) pairs, computing what is missing; remembers results."""

    def __init__(self, executor):
        self.executor = executor
        self.results: list[Result] = []
        self._memo: dict[str, Result] = {}

    def ensure(self, stage_name: str, cfg: dict) -> Result:
        """Make the store of ``stage_name`` under ``cfg`` exist and be complete; return where it is."""
        st = STAGES[stage_name]
        if not st.available():
            raise RuntimeError(f"stage {stage_name!r} needs walker functions that are not installed")
        inputs = {label: self.ensure(name, c).path for label, (name, c) in st.inputs(cfg).items()}
        key = stage_key(stage_name, cfg)
        if key in self._memo:
            return self._memo[key]
        path = stage_path(stage_name, cfg, key)
        t0 = time.perf_counter()
        tiles = 0
        state = store.status(path, key, cache.code_version(*st.sources))
        if state == "complete":
            status = "cached"
            store.clear_stale_lock(path)
        else:
            with store.lock(path):
                status, tiles = self._compute(st, cfg, inputs, key, path)
        res = Result(
            st.name,
            cfg["gamma"] if st.per_gamma else None,
            key,
            path,
            status,
            time.perf_counter() - t0,
            tiles,
        )
        where = f"gamma={cfg['gamma']:g}" if st.per_gamma else "all gammas"
        extra = f", {tiles} tiles" if tiles else ""
        log.info("%-10s %s: %s in %.2f s%s -> %s", st.name, where, status, res.seconds, extra, path)
        self._memo[key] = res
        self.results.append(res)
        return res

    def _compute(self, st, cfg, inputs, key, path) -> tuple[str, int]:
        code = cache.code_version(*st.sources)
        # Again, under the lock: another process may have finished (or repaired) it meanwhile.
        state = store.status(path, key, code)
        store.remove_temps(path)  # under the lock, any temp dir is a dead writer's leftover
        if state == "complete":
            return "cached", 0
        repaired = False
        if state == "damaged":
            why = store.damage(path)
            bad = store.bad_tiles(path) if st.tiled and store.is_tiled(path) else []
            # Only tile data damaged: recompute those tiles. Anything else: rebuild the store.
            if bad and store.damage_outside_tiles(path) is None:
                log.warning(
                    "%s: store %s is damaged (%s): recomputing %d tiles", st.name, path, why, len(bad)
                )
                store.reopen(path, bad)
                state, repaired = "partial", True
            else:
                log.warning("%s: store %s is damaged (%s): rebuilding it", st.name, path, why)
                state = "mismatch"
        if state == "partial" and not (
            st.tiled and store.is_tiled(path) and store.damage_outside_tiles(path, marks=False) is None
        ):
            log.warning("%s: partial store %s is torn or damaged: rebuilding it", st.name, path)
            state = "mismatch"
        sub = stage_config(st.name, cfg)
        attrs = store.provenance(
            st.name,
            cfg["gamma"] if st.per_gamma else None,
            OmegaConf.to_yaml(sub),
            key,
            code,
        )
        attrs["inputs"] = str({n: os.path.basename(p) for n, p in inputs.items()})
        if not st.tiled:
            ds = st.build(cfg, inputs)
            ds.attrs.update({k: v for k, v in attrs.items() if k != "complete"})
            if st.summary is not None:  # first: a published store always has its summary
                store.write_summary(path, st.summary(ds))
            store.publish(path, ds)
            return "computed", 0
        tiling = st.template(cfg)
        if state == "partial":
            bad = store.bad_tiles(path)
            if bad is None:  # unreadable array metadata: start again
                log.warning("%s: partial store %s is torn: rebuilding it", st.name, path)
                state = "mismatch"
            elif bad:
                log.warning("%s: %d done tiles of %s are damaged: recomputing them", st.name, len(bad), path)
                store.reopen(path, bad)
        resumed = state == "partial"
        done = store.done_mask(path) if resumed else np.zeros(tiling.n_tiles, dtype=bool)
        todo = [(int(i), int(j)) for i, j in zip(*(~done).nonzero(), strict=True)]
        # The cost pass comes before the template's thread starts: beside that thread's Python (zarr,
        # holding the GIL) it took several times as long (0.03 s alone, 0.13-0.27 s beside it at
        # 1024^2), and a full grid's costs are timings, which it also disturbed.
        if st.tile_cost is not None and len(todo) > 1:
            costs = {ij: float(st.tile_cost(cfg, inputs, tiling.window(*ij))) for ij in todo}
            todo.sort(key=lambda ij: -costs[ij])
        if not resumed:
            store.remove(path)
            ds = tiling.dataset
            ds.attrs.update(attrs)
            if self.executor.address:  # workers elsewhere cannot wait on this process
                store.create_template(path, ds, tiling.n_tiles)
            else:  # written while the first tiles compute; their writes wait for it
                start_template(path, ds, tiling.n_tiles)
        try:
            self.executor.run(tile_tasks(st.name, cfg, inputs, path, tiling, todo, key))
        finally:
            finish_template(path)
        # Each tile's checksums are its writer's (of the values written) or were checked against the
        # data by bad_tiles above when resuming; a later cache check re-reads everything.
        store.mark_complete(path, verify=False)
        return ("resumed" if resumed or repaired else "computed"), len(todo)
