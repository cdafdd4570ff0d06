"""Artifact keys: sha256 of what a stage reads, the keys of its inputs and the code that computes it.

Why our own code version: numba's cache is per source file and says nothing about what changed in
the numerics, so the key hashes the text of every module of ``walker/`` plus the stage module. A
change to a docstring of walker recomputes; that is the price of never reusing stale numbers.
The key is a deterministic JSON dump (sorted keys) hashed with sha256, as pangeo-forge does.
"""

from __future__ import annotations

import hashlib
import json
from functools import cache
from pathlib import Path

__all__ = ["SCHEMA_VERSION", "code_version", "select", "artifact_key", "canonical_json"]

# Bump when the layout of any store changes: old stores are then never reused.
SCHEMA_VERSION = 2  # 2: tile_checksum array and checksums attr (damage detection)

_WALKER_DIR = Path(__file__).resolve().parent.parent / "walker"


def _hash_files(paths) -> str:
    h = hashlib.sha256()
    for p in sorted(Path(x) for x in paths):
        h.update(p.name.encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()


@cache
def code_version(stage_file: str) -> str:
    """sha256 of the sources of ``walker/**/*.py`` and of ``stage_file`` (first 16 hex digits)."""
    files = [p for p in _WALKER_DIR.rglob("*.py") if "__pycache__" not in p.parts]
    return _hash_files([*files, stage_file])[:16]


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
