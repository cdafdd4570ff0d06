"""Which store a (stage, config) pair is: the part of the config it reads, its key and its path,
computed without touching storage."""

from __future__ import annotations

from ..config import model_record, relevant_grid
from ..stages import STAGES
from ..store import artifact_key, normalize_root, select, store_path
from ..store import keys as store_keys

__all__ = ["stage_config", "stage_key", "stage_path", "stage_code"]


def stage_config(stage_name: str, cfg: dict) -> dict:
    """The parts of the resolved config the stage reads (they enter its key and its provenance).

    A grid keeps only its own frame's window: ``grid.theta1`` does not change a rotated grid. Every
    stage reads the walker model (``model``: its name and parameters, :func:`model_record`), so
    stores of different models never share a key.
    """
    sub = select(cfg, STAGES[stage_name].reads)
    sub["model"] = model_record(cfg)
    if isinstance(sub.get("grid"), dict):
        sub["grid"] = relevant_grid(sub["grid"])
    return sub


def stage_code(stage_name: str) -> str:
    """The code version of a stage: every walker and pipeline module its module imports
    (:mod:`pipeline.store.code`)."""
    return store_keys.code_version(STAGES[stage_name].module)


def stage_key(stage_name: str, cfg: dict, input_keys: dict | None = None) -> str:
    """The artifact key of ``stage_name`` under ``cfg``, computed without touching storage.
    ``input_keys`` (label -> key of each of the stage's inputs), when the caller has them already;
    otherwise they are computed the same way, down the inputs' own inputs."""
    st = STAGES[stage_name]
    if input_keys is None:
        input_keys = {label: stage_key(name, c) for label, (name, c) in st.inputs(cfg).items()}
    return artifact_key(st.name, stage_config(st.name, cfg), input_keys, stage_code(st.name))


def stage_path(stage_name: str, cfg: dict, key: str | None = None) -> str:
    """Where the store of ``stage_name`` under ``cfg`` lives (absolute for local paths, so that dask
    workers with another working directory write the same store)."""
    st = STAGES[stage_name]
    key = key or stage_key(stage_name, cfg)
    root = normalize_root(cfg["output"]["root"])
    return store_path(root, st.name, key, cfg["gamma"] if st.per_gamma else None)
