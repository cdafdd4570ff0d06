"""Making a stage's store exist: key, cache check, lock, template, missing tiles, completion.

As little logic as possible lives here; each step is one call into :mod:`pipeline.cache`,
:mod:`pipeline.store` or a stage's own functions. :func:`ensure` is the whole algorithm:

1. compute the key from what the stage reads, its inputs' keys and the code version;
2. a complete store with that key is reused ("cached");
3. otherwise, holding the store's lock: a partial store with the same key is resumed ("resumed"),
   anything else is rebuilt from a fresh template ("computed"); only tiles whose ``done`` mark is
   missing run, one dask task per tile; the store is marked complete after the last one.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from dataclasses import dataclass

from omegaconf import OmegaConf

from . import cache, store
from .grids import relevant_grid
from .stages import STAGES

__all__ = ["Result", "Runner", "stage_config", "stage_key", "KILL_ENV"]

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
    return cache.artifact_key(st.name, stage_config(st.name, cfg), inputs, cache.code_version(st.module_file))


def stage_path(stage_name: str, cfg: dict, key: str | None = None) -> str:
    """Where the store of ``stage_name`` under ``cfg`` lives (absolute for local paths)."""
    st = STAGES[stage_name]
    key = key or stage_key(stage_name, cfg)
    root = cfg["output"]["root"]
    # Absolute, so that dask workers with another working directory write the same store.
    root = os.path.abspath(root)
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


def run_tile(
    stage_name: str, cfg: dict, inputs: dict, path: str, ij: tuple[int, int], window: dict
) -> tuple[int, int]:
    """One dask task: compute tile ``ij`` (``window``: dim -> slice) of a tiled stage and write it
    (data first, then its ``done`` mark)."""
    st = STAGES[stage_name]
    if os.environ.get(DELAY_ENV):
        time.sleep(float(os.environ[DELAY_ENV]))
    st_ds = st.tile(cfg, inputs, window)
    store.write_tile(path, st_ds, window, ij)
    _maybe_die()
    return ij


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
        state = store.status(path, key, cache.code_version(st.module_file))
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
        code = cache.code_version(st.module_file)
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
        if not resumed:
            store.remove(path)
            ds = tiling.dataset
            ds.attrs.update(attrs)
            store.create_template(path, ds, tiling.n_tiles)
        import dask

        n = 0
        for _attempt in range(3):
            done = store.done_mask(path)
            todo = [(int(i), int(j)) for i, j in zip(*(~done).nonzero(), strict=True)]
            tasks = [
                dask.delayed(run_tile, pure=False)(st.name, cfg, inputs, path, ij, tiling.window(*ij))
                for ij in todo
            ]
            self.executor.run(tasks)
            n += len(todo)
            try:
                store.mark_complete(path)
                break
            except store.DamagedTiles as exc:  # changed under us since written: compute them again
                log.warning("%s: %s", st.name, exc)
        else:
            raise store.StoreError(f"store {path}: tiles keep failing their checksums; giving up")
        return ("resumed" if resumed or repaired else "computed"), n
