"""Store keys: sha256 of what a stage reads, the keys of its inputs and the code that computes it.

The code version (:mod:`pipeline.store.code`) hashes every walker and pipeline module the stage's
module imports, found from the import graph, without docstrings and comments.
The key is a deterministic JSON dump (sorted keys) hashed with sha256, as pangeo-forge does.
"""

from __future__ import annotations

import hashlib
import json

from .code import code_version

__all__ = ["SCHEMA_VERSION", "code_version", "select", "artifact_key", "canonical_json"]

# Bump when the layout of any store changes: old stores are then never reused.
# 2: tile_checksum array and checksums attr (damage detection); 3: tiled ones from tiles; 4: metadata,
# root attrs and summary sealed (metadata_checksums, attrs_sha256, summary_sha256); 5: attr inputs is
# JSON (was a Python repr)
SCHEMA_VERSION = 5


def canonical_json(obj) -> str:
    """The deterministic JSON text that keys are hashed from (sorted keys, no spaces)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def select(cfg: dict, reads) -> dict:
    """The parts of a resolved config (plain dict) that a stage reads, by dotted key.

    Example keys: ``"grid"`` (the whole section), ``"steps.n_max"`` (one value).
    """
    out = {}
    for dotted in reads:
        src, dst = cfg, out
        parts = dotted.split(".")
        for p in parts[:-1]:
            src = src[p]
            dst = dst.setdefault(p, {})
        dst[parts[-1]] = src[parts[-1]]
    return out


def artifact_key(stage: str, config: dict, inputs: dict, code: str) -> str:
    """sha256 (hex) of the stage name, the config values it reads, its inputs' keys and the code version."""
    payload = {
        "stage": stage,
        "schema_version": SCHEMA_VERSION,
        "config": config,
        "inputs": dict(inputs),
        "code_version": code,
    }
    return hashlib.sha256(canonical_json(payload).encode()).hexdigest()
