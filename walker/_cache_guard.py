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


def source_hash() -> str:
    """sha256 (hex) over the names and contents of walker's ``*.py`` files."""
    h = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(_PKG, "*.py"))):
        h.update(os.path.basename(path).encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()


def _cache_dir() -> str:
    from numba.core import config
    from numba.core.caching import UserProvidedCacheLocator

    if config.CACHE_DIR:
        sub = UserProvidedCacheLocator.get_suitable_cache_subpath(os.path.join(_PKG, "model.py"))
        return os.path.join(config.CACHE_DIR, sub)
    return os.path.join(_PKG, "__pycache__")


def invalidate_stale_kernels() -> bool:
    """Drop walker's cached kernels if the sources changed since they were written.

    Returns True when files were dropped. Never raises: an unwritable cache only costs compile time.
    """
    try:
        digest = source_hash()
        cache = _cache_dir()
        stamp = os.path.join(cache, "walker-sources.sha256")
        try:
            with open(stamp) as f:
                if f.read().strip() == digest:
                    return False
        except OSError:
            pass
        for path in glob.glob(os.path.join(cache, "*.nbi")) + glob.glob(os.path.join(cache, "*.nbc")):
            try:
                os.remove(path)
            except OSError:
                pass
        os.makedirs(cache, exist_ok=True)
        tmp = f"{stamp}.{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(digest)
        os.replace(tmp, stamp)
        return True
    except Exception:  # noqa: BLE001 - the guard must never break an import
        return False
