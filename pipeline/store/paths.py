"""Where stores live: ``<root>/store/<stage>/gamma=<g>-<hash8>.zarr``, locally or at an fsspec URL."""

from __future__ import annotations

import os

from ..config.roots import is_url, normalize_root

__all__ = ["is_url", "normalize_root", "fs", "exists", "store_path", "summary_path", "tmp_path"]


def fs(path: str):
    """``(filesystem, path)`` of an fsspec URL."""
    import fsspec

    return fsspec.core.url_to_fs(path)


def exists(path: str) -> bool:
    """Whether anything is at ``path`` (a local path or a URL)."""
    if is_url(path):
        f, p = fs(path)
        return f.exists(p)
    return os.path.exists(path)


def store_path(root: str, stage: str, key: str, gamma: float | None) -> str:
    """``<root>/store/<stage>/gamma=<g>-<hash8>.zarr`` (``<hash8>.zarr`` for stages over all gammas)."""
    name = f"{key[:8]}.zarr" if gamma is None else f"gamma={float(gamma):g}-{key[:8]}.zarr"
    return os.path.join(root, "store", stage, name)  # "/"-joined: right for URLs too


def summary_path(path: str) -> str:
    """``<store>.summary.json``: the small JSON summary some stages write next to their store."""
    return path[: -len(".zarr")] + ".summary.json" if path.endswith(".zarr") else path + ".summary.json"


def tmp_path(path: str) -> str:
    """A fresh temp path next to ``path`` (``<path>.tmp-<pid>-<random>``): a writer's staging area."""
    import uuid

    return f"{path}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"
