"""Fault injection for the crash-safety tests, in one place: environment variables that make a run
die, run out of space or slow down at named points. Never set outside tests.

- ``WALKBASIN_TEST_KILL_AT=point``: SIGKILL this process at a named point ("template": template
  written in its temp dir, not renamed; "tile": a tile's data written, no checksum/done mark yet;
  "complete": every tile done and verified, complete=True not yet written; "consolidate":
  complete=True written to .zattrs, .zmetadata not refreshed; "publish": a whole store written, not
  renamed);
- ``WALKBASIN_TEST_ENOSPC_AFTER_TILES=N``: the tile writer raises ENOSPC after N tiles (a full disk);
- ``WALKBASIN_TEST_KILL_AFTER_TILES=N``: SIGKILL after N tiles were written;
- ``WALKBASIN_TEST_TILE_DELAY=seconds``: every tile task sleeps first (so that a test can kill a
  dask worker, or interrupt a run, mid-way).
"""

from __future__ import annotations

import errno
import os
import signal
import threading
import time

__all__ = [
    "KILL_AT_ENV",
    "ENOSPC_ENV",
    "KILL_AFTER_TILES_ENV",
    "TILE_DELAY_ENV",
    "kill_at",
    "maybe_enospc",
    "after_tile",
    "tile_delay",
]

KILL_AT_ENV = "WALKBASIN_TEST_KILL_AT"
ENOSPC_ENV = "WALKBASIN_TEST_ENOSPC_AFTER_TILES"
KILL_AFTER_TILES_ENV = "WALKBASIN_TEST_KILL_AFTER_TILES"
TILE_DELAY_ENV = "WALKBASIN_TEST_TILE_DELAY"
_counts = {"enospc": 0, "tiles": 0}
_lock = threading.Lock()


def kill_at(point: str) -> None:
    """SIGKILL this process if ``WALKBASIN_TEST_KILL_AT`` names ``point``."""
    if os.environ.get(KILL_AT_ENV) == point:
        os.kill(os.getpid(), signal.SIGKILL)


def _count(name: str, env: str) -> bool:
    """Count one event of ``name``; True once the count exceeds ``env``'s limit (unset: never)."""
    limit = os.environ.get(env)
    if not limit:
        return False
    with _lock:
        _counts[name] += 1
        return _counts[name] > int(limit)


def maybe_enospc(path: str) -> None:
    """Raise ENOSPC from the tile writer past ``WALKBASIN_TEST_ENOSPC_AFTER_TILES`` tiles."""
    if _count("enospc", ENOSPC_ENV):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)


def after_tile() -> None:
    """SIGKILL this process once ``WALKBASIN_TEST_KILL_AFTER_TILES`` tiles were written."""
    limit = os.environ.get(KILL_AFTER_TILES_ENV)
    if limit:
        with _lock:
            _counts["tiles"] += 1
            if _counts["tiles"] >= int(limit):
                os.kill(os.getpid(), signal.SIGKILL)


def tile_delay() -> None:
    """Sleep ``WALKBASIN_TEST_TILE_DELAY`` seconds (a tile task's first act)."""
    if os.environ.get(TILE_DELAY_ENV):
        time.sleep(float(os.environ[TILE_DELAY_ENV]))
