"""What an ``output.root`` is: a local directory or an fsspec URL, and its absolute form."""

from __future__ import annotations

import os

__all__ = ["is_url", "normalize_root", "is_fs_root", "ROOT_REFUSED"]

ROOT_REFUSED = "a directory below the file-system root (a run writes a tree of directories there)"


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


def is_fs_root(path: str) -> bool:
    """True for a local path that is the file-system root (``/``, ``//``, ``/tmp/..``, ``file:///``,
    a link to ``/``): a run would scatter its directories there."""
    if is_url(normalize_root(path)):
        return False
    real = os.path.realpath(normalize_root(path))
    return os.path.dirname(real) == real
