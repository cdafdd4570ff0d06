"""What an ``output.root`` is: a local directory or an fsspec URL, and its absolute form."""

from __future__ import annotations

import os

__all__ = ["is_url", "normalize_root"]


def is_url(path: str) -> bool:
    """True for an fsspec URL (``s3://bucket/walkbasin``, ``gs://...``, ``memory://...``): stores there
    are written in place, without the lock and the temp-and-rename of a POSIX file system.
    ``file://`` roots are made plain paths by :func:`normalize_root` first."""
    return "://" in str(path)


def normalize_root(root: str) -> str:
    """``output.root`` as the runner uses it: an absolute local path (``file://`` stripped) or a URL."""
    if str(root).startswith("file://"):
        root = str(root)[len("file://") :]
    return str(root).rstrip("/") if is_url(root) else os.path.abspath(root)
