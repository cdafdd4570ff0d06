"""Keep numba's on-disk cache of walker's kernels consistent with walker's sources.

numba's ``cache=True`` checks only the timestamp of the file that defines a function; a kernel that
calls (and inlines) functions from another walker module is silently reused after that other module
changed. Before the first kernel is compiled (:func:`prepare_kernel_cache`, called by
:mod:`walker._jit`), a hash of every walker source file is compared with a stamp kept next to the
cache; when it differs, walker's cache files are dropped so every kernel is compiled afresh.

Where numba caches: ``NUMBA_CACHE_DIR`` when set (it must be writable), else next to the sources
(``__pycache__``), else numba's user-wide directory (``~/.cache/numba``). When none of them is
writable -- an installed package run by a service account, a container with a read-only home --
numba's own ``cache=True`` raises "no locator available" while the kernels are defined; instead the
kernels go to a directory of the system's temporary directory, with a one-line notice, and only when
that is not writable either does :class:`KernelCacheError` say (in one line) to set
``NUMBA_CACHE_DIR``.
"""

from __future__ import annotations

import glob
import hashlib
import os

__all__ = ["source_hash", "invalidate_stale_kernels", "prepare_kernel_cache", "KernelCacheError"]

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


class KernelCacheError(RuntimeError):
    """No writable directory for numba's compiled kernels; the message is one line."""


def _writable(path: str) -> bool:
    """True when ``path`` exists or can be made, and a file can be created in it (numba's own test)."""
    import tempfile

    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
        return True
    except OSError:
        return False


def _user_wide_dir() -> str:
    """numba's user-wide cache directory (``numba.core.caching.UserWideCacheLocator``)."""
    from numba.misc.appdirs import AppDirs

    return AppDirs(appname="numba", appauthor=False).user_cache_dir


def _fallback_dir() -> str:
    import tempfile

    uid = os.getuid() if hasattr(os, "getuid") else "user"
    return os.path.join(tempfile.gettempdir(), f"walkbasin-numba-cache-{uid}")


_PREPARED: list[str] = []  # the cache root chosen by prepare_kernel_cache, once per process


def prepare_kernel_cache() -> str:
    """Choose where numba caches walker's kernels and drop stale ones; once per process.

    Returns the cache root in use: ``NUMBA_CACHE_DIR``, ``"in-tree"`` (``__pycache__`` beside the
    sources), numba's user-wide directory, or the temporary fallback (which it also sets as
    ``NUMBA_CACHE_DIR``, so that dask worker processes started later use it too). Raises
    :class:`KernelCacheError` when no candidate is writable. Called before any kernel is defined
    (:mod:`walker._jit`); the CLI calls it before a run, to stop with one line instead.
    """
    if _PREPARED:
        return _PREPARED[0]
    import sys

    from numba.core import config

    dirs = sorted({os.path.dirname(p) for p in _sources()})
    given = os.environ.get("NUMBA_CACHE_DIR") or config.CACHE_DIR
    if given:
        if not _writable(given):
            raise KernelCacheError(
                f"NUMBA_CACHE_DIR={given} is not a writable directory: set NUMBA_CACHE_DIR to one that is"
            )
        config.CACHE_DIR = given
        root = given
    elif all(_writable(os.path.join(d, "__pycache__")) for d in dirs):
        root = "in-tree"
    elif _writable(_user_wide_dir()):
        root = config.CACHE_DIR = _user_wide_dir()
    else:
        root = _fallback_dir()
        if not _writable(root):
            raise KernelCacheError(
                "numba cannot cache walker's kernels (the package directory, the user cache directory and "
                f"{root} are not writable): set NUMBA_CACHE_DIR to a writable directory"
            )
        os.environ["NUMBA_CACHE_DIR"] = config.CACHE_DIR = root
        print(
            f"walkbasin: the package directory and the user cache are not writable; numba caches the "
            f"kernels in {root} (set NUMBA_CACHE_DIR to choose)",
            file=sys.stderr,
        )
    invalidate_stale_kernels()
    _PREPARED.append(root)
    return root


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
