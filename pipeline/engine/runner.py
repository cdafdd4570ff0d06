"""Making a stage's store exist: key, cache check, lock, template, missing tiles, completion.

As little logic as possible lives here; each step is one call into :mod:`pipeline.store` or a
stage's own functions. :meth:`Runner.ensure` is the whole algorithm:

1. compute the key from what the stage reads, its inputs' keys and the code version;
2. a complete store with that key is reused ("cached");
3. otherwise, holding the store's lock: a partial store with the same key is resumed ("resumed"),
   anything else is rebuilt from a fresh template ("computed"); only tiles whose ``done`` mark is
   missing run, one dask task per tile (costly tiles first; locally, the template is written
   while the first ones compute); the store is marked complete after the last one.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from .. import store
from ..config import model_of
from ..stages import STAGES
from .keys import stage_code, stage_config, stage_key, stage_path
from .tiles import finish_template, start_template, tile_tasks

__all__ = ["Result", "Runner"]

log = logging.getLogger("pipeline")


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


class Runner:
    """Ensures stores exist for (stage, config) pairs, computing what is missing; remembers results."""

    def __init__(self, executor):
        self.executor = executor
        self.results: list[Result] = []
        self.jobs: list[tuple[str, dict]] = []  # (stage, config) of every store ensured, cached ones too
        self.configs: dict[str, dict] = {}  # store path -> the config it was ensured under (first)
        self._memo: dict[str, Result] = {}

    def ensure(self, stage_name: str, cfg: dict) -> Result:
        """Make the store of ``stage_name`` under ``cfg`` exist and be complete; return where it is."""
        st = STAGES[stage_name]
        made = {label: self.ensure(name, c) for label, (name, c) in st.inputs(cfg).items()}
        inputs = {label: r.path for label, r in made.items()}
        # the key from the inputs' keys just made: stage_key would walk every input's inputs again
        key = stage_key(stage_name, cfg, {label: r.key for label, r in made.items()})
        self.jobs.append((stage_name, cfg))
        if key in self._memo:
            return self._memo[key]
        path = stage_path(stage_name, cfg, key)
        t0 = time.perf_counter()
        tiles = 0
        if store.status(path, key, stage_code(st.name)) == "complete":  # the check results.open makes
            status = "cached"
            store.clear_stale_lock(path)
        else:
            with store.lock(path):
                status, tiles = self._compute(st, cfg, inputs, key, path)
        gamma = cfg["gamma"] if st.per_gamma else None
        res = Result(st.name, gamma, key, path, status, time.perf_counter() - t0, tiles)
        where = f"gamma={cfg['gamma']:g}" if st.per_gamma else "all gammas"
        extra = f", {tiles} tiles" if tiles else ""
        log.info("%-10s %s: %s in %.2f s%s -> %s", st.name, where, status, res.seconds, extra, path)
        self._memo[key] = res
        self.results.append(res)
        self.configs[path] = cfg
        return res

    def _state(self, st, path, key, code) -> tuple[str, bool]:
        """The store's state under the lock, with damaged tiles reopened: ``(state, repaired)``,
        state ``complete`` | ``partial`` (resume it) | anything else (rebuild it)."""
        state, why = store.check(path, key, code)
        store.remove_temps(path)  # under the lock, any temp dir is a dead writer's leftover
        repaired = False
        if state == "damaged":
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
        if state == "partial":
            bad = store.bad_tiles(path)
            if bad is None:  # unreadable array metadata: start again
                log.warning("%s: partial store %s is torn: rebuilding it", st.name, path)
                state = "mismatch"
            elif bad:
                log.warning("%s: %d done tiles of %s are damaged: recomputing them", st.name, len(bad), path)
                store.reopen(path, bad)
        return state, repaired

    def _compute(self, st, cfg, inputs, key, path) -> tuple[str, int]:
        from omegaconf import OmegaConf

        code = stage_code(st.name)
        # Again, under the lock: another process may have finished (or repaired) it meanwhile.
        state, repaired = self._state(st, path, key, code)
        if state == "complete":
            return "cached", 0
        gamma = cfg["gamma"] if st.per_gamma else None
        attrs = store.provenance(
            st.name,
            gamma,
            OmegaConf.to_yaml(stage_config(st.name, cfg)),
            key,
            code,
            inputs,
            model=model_of(cfg),
        )
        datasets = {label: store.open_dataset(p) for label, p in inputs.items()}
        if not st.tiled:
            ds = st.build(cfg, datasets)
            ds.attrs.update({k: v for k, v in attrs.items() if k != "complete"})
            store.publish(path, ds, st.summary(ds) if st.summary is not None else None)
            return "computed", 0
        context = st.prepare(cfg, datasets) if st.prepare is not None else None
        tiling = st.template(cfg, context)
        resumed = state == "partial"
        done = store.done_mask(path) if resumed else np.zeros(tiling.n_tiles, dtype=bool)
        todo = [(int(i), int(j)) for i, j in zip(*(~done).nonzero(), strict=True)]
        # The cost pass comes before the template's thread starts: beside that thread's Python (zarr,
        # holding the GIL) it takes several times as long, and a full grid's costs are timings,
        # which it would also disturb.
        if st.tile_cost is not None and len(todo) > 1:
            costs = {ij: float(st.tile_cost(cfg, context, tiling.window(*ij))) for ij in todo}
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
            self.executor.run(tile_tasks(st.name, cfg, context, path, tiling, todo, key))
        finally:
            finish_template(path)
        # Each tile's checksums are its writer's (of the values written) or were checked against the
        # data by bad_tiles above when resuming; a later cache check re-reads everything.
        store.mark_complete(path, verify=False)
        return ("resumed" if resumed or repaired else "computed"), len(todo)
