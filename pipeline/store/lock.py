"""One writer per store on a POSIX file system: ``<path>.lock``, created with ``O_CREAT | O_EXCL``.

A second process on the same store waits, then finds the store complete. A lock left by a process
that died on this host (SIGKILL) is broken; one from another host is waited for. At a URL there is
no ``O_EXCL``: no lock (one writer per store is the user's to arrange there).
"""

from __future__ import annotations

import contextlib
import os
import socket
import time

from .errors import StoreError
from .paths import is_url

__all__ = ["lock", "clear_stale_lock"]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def lock(path: str, timeout: float = 3600.0, poll: float = 0.2):
    """Hold ``<path>.lock`` (``O_CREAT | O_EXCL``) while computing one store.

    A second process on the same store waits here, then finds the store complete. A lock left by a
    process that died on this host (SIGKILL) is broken; one from another host is waited for until
    ``timeout`` seconds, then :class:`StoreError` says which file to remove.
    """
    if is_url(path):
        # No O_EXCL on object stores: one writer per store is the user's to arrange there (docs/clusters.md).
        yield
        return
    lock_path = path + ".lock"
    os.makedirs(os.path.dirname(lock_path) or ".", exist_ok=True)
    me = f"{socket.gethostname()} {os.getpid()}"
    start = time.monotonic()
    while True:
        try:
            fd = os.open(lock_path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            _break_if_stale(lock_path)
            if time.monotonic() - start > timeout:
                raise StoreError(
                    f"store {path} is locked by another process; remove {lock_path} if none"
                ) from None
            time.sleep(poll)
            continue
        with os.fdopen(fd, "w") as f:
            f.write(me)
        break
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.remove(lock_path)


def clear_stale_lock(path: str) -> None:
    """Remove ``<path>.lock`` if the process that held it died on this host (tidying after a crash)."""
    if not is_url(path) and os.path.exists(path + ".lock"):
        _break_if_stale(path + ".lock")


def _break_if_stale(lock_path: str) -> None:
    try:
        with open(lock_path) as f:
            content = f.read()
        host, pid = content.split()
    except (FileNotFoundError, ValueError):
        return  # vanished, or being written right now: look again next poll
    if host != socket.gethostname() or _pid_alive(int(pid)):
        return
    import fcntl

    # Breakers on this host take turns (flock is released by the kernel if a breaker dies), and each
    # re-reads the lock under that turn: a fresh lock created after a first breaker removed the
    # stale one is never removed by a second breaker that had read the stale content.
    with open(lock_path + ".break", "a") as guard:
        fcntl.flock(guard, fcntl.LOCK_EX)
        try:
            with open(lock_path) as f:
                if f.read() != content:
                    return
            os.remove(lock_path)
        except FileNotFoundError:
            return
        finally:
            fcntl.flock(guard, fcntl.LOCK_UN)
