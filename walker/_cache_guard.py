"""Keep numba's on-disk cache of walker's kernels consistent with walker's sources.

numba's ``cache=True`` checks only the timestamp of the file that defines a function; a kernel that
calls (and inlines) functions from another walker module is silently reused after that other module
changed. At import, a hash of every walker source file is compared with a stamp kept next to the
cache; when it differs, walker's cache files are dropped so every kernel is compiled afresh.
"""

from __future__ import annotations

import glob
import hashlib
import os

__all__ = ["source_hash", "invalidate_stale_kernels"]

_PKG = os.path.dirname(os.path.abspath(__file__))


def _sources() -> list[str]:
    """walker's ``*.py`` files, its sub-packages' included, sorted by path."""
    return sorted(glob.glob(os.path.join(_PKG, "**", "*.py"), recursive=True))


def source_hash() -> str:
    """sha256 (hex) over the paths (relative to the package) and contents of walker's ``*.py`` files."""
    h = hashlib.sha256()
    for path in _sources():
        h.update(os.path.relpath(path, _PKG).encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()


def _cache_dirs() -> list[str]:
    """Where numba keeps the cached kernels of each walker source directory (one per directory)."""
    from numba.core import config
    from numba.core.caching import UserProvidedCacheLocator

    dirs = sorted({os.path.dirname(p) for p in _sources()})
    if config.CACHE_DIR:
        return [
            os.path.join(
                config.CACHE_DIR, UserProvidedCacheLocator.get_suitable_cache_subpath(os.path.join(d, "x.py"))
            )
            for d in dirs
        ]
    return [os.path.join(d, "__pycache__") for d in dirs]


def invalidate_stale_kernels() -> bool:
    """Drop walker's cached kernels if the sources changed since they were written.

    Returns True when files were dropped. Never raises: an unwritable cache only costs compile time.
    """
    try:
        digest = source_hash()
        caches = _cache_dirs()
        stamp = os.path.join(caches[0], "walker-sources.sha256")
        try:
            with open(stamp) as f:
                if f.read().strip() == digest:
                    return False
        except OSError:
            pass
        for cache in caches:
            for path in glob.glob(os.path.join(cache, "*.nbi")) + glob.glob(os.path.join(cache, "*.nbc")):
                try:
                    os.remove(path)
                except OSError:
                    pass
        os.makedirs(caches[0], exist_ok=True)
        tmp = f"{stamp}.{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(digest)
        os.replace(tmp, stamp)
        return True
    except Exception:  # noqa: BLE001 - the guard must never break an import
        return False
