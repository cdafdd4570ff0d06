"""One writer per store on a POSIX file system: ``<path>.lock``, created with ``O_CREAT | O_EXCL``.

A second process on the same store waits, then finds the store complete. A lock left by a process
that died on this host (SIGKILL) is broken; one from another host is waited for. Breakers take
turns on ``<path>.lock.break``, which the last of them removes (and the next run, if a SIGKILL left
it). At a URL there is no ``O_EXCL``: no lock (one writer per store is the user's to arrange there).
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
    _remove_idle_guard(lock_path + ".break")  # a breaker's, left by a SIGKILL
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.remove(lock_path)


def clear_stale_lock(path: str) -> None:
    """Remove ``<path>.lock`` if the process that held it died on this host, and a breakers' guard
    ``<path>.lock.break`` that no process holds (tidying after a crash: SIGKILL while breaking)."""
    if is_url(path):
        return
    if os.path.exists(path + ".lock"):
        _break_if_stale(path + ".lock")
    _remove_idle_guard(path + ".lock.break")


@contextlib.contextmanager
def _guard(guard_path: str):
    """Hold the breakers' guard file ``guard_path`` (flock, exclusive) and remove it on leaving.

    Removing it while held is safe because every holder checks, once it has the flock, that the
    file it locked is still the one at ``guard_path`` (same inode); a breaker that locked a removed
    file opens the path again. So no guard outlives the breakers that used it."""
    import fcntl

    while True:
        fd = os.open(guard_path, os.O_CREAT | os.O_RDWR, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            if _same_file(fd, guard_path):
                break
        except BaseException:
            os.close(fd)
            raise
        os.close(fd)  # locked a guard another breaker removed meanwhile: take the new one
    try:
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.remove(guard_path)
        os.close(fd)  # closing releases the flock


def _same_file(fd: int, path: str) -> bool:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    own = os.fstat(fd)
    return (st.st_ino, st.st_dev) == (own.st_ino, own.st_dev)


def _remove_idle_guard(guard_path: str) -> None:
    """Remove ``guard_path`` if it exists and no breaker holds it (a flock taken without waiting)."""
    import fcntl

    try:
        fd = os.open(guard_path, os.O_RDWR)
    except FileNotFoundError:
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:  # a breaker holds it: it removes it when done
        os.close(fd)
        return
    try:
        if _same_file(fd, guard_path):
            os.remove(guard_path)
    finally:
        os.close(fd)


def _break_if_stale(lock_path: str) -> None:
    try:
        with open(lock_path) as f:
            content = f.read()
        host, pid = content.split()
    except (FileNotFoundError, ValueError):
        return  # vanished, or being written right now: look again next poll
    if host != socket.gethostname() or _pid_alive(int(pid)):
        return
    # Breakers on this host take turns (flock is released by the kernel if a breaker dies), and each
    # re-reads the lock under that turn: a fresh lock created after a first breaker removed the
    # stale one is never removed by a second breaker that had read the stale content.
    with _guard(lock_path + ".break"):
        try:
            with open(lock_path) as f:
                if f.read() != content:
                    return
            os.remove(lock_path)
        except FileNotFoundError:
            return
