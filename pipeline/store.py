"""Zarr stores of the data contract: naming, provenance, template-then-region writes, crash safety.

Life of a tiled store (see README, "Caching and resumption"):

1. :func:`create_template` writes metadata, coordinates, attrs (``complete=False``) and an all-False
   ``done`` mask (one element per tile, one zarr chunk each) into ``<path>.tmp-<pid>-<rand>`` and
   renames it into place: a crash while it is being written leaves only a temp dir nobody trusts.
2. Each tile task writes its data with ``to_zarr(region=...)``, then its own element of ``done``.
   A tile is exactly one chunk of every variable, so writers never share a chunk, and a tile that
   was killed half way has no ``done`` mark and is simply written again.
3. :func:`mark_complete` sets ``complete=True`` once every ``done`` element is True.

Small stages are written whole by :func:`publish` (temp dir, ``complete=True``, rename).
Two processes on the same store are serialised by :func:`lock` (a ``<path>.lock`` file created
with ``O_CREAT | O_EXCL``; a lock whose process has died on this host is broken).

Stores use zarr format 2 with consolidated metadata, so ``xarray.open_zarr(path)`` opens them
quickly and without warnings.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import shutil
import socket
import time
import uuid
from importlib import metadata

import numpy as np

from .cache import SCHEMA_VERSION

__all__ = [
    "DONE",
    "StoreError",
    "store_path",
    "provenance",
    "status",
    "lock",
    "remove",
    "remove_temps",
    "create_template",
    "write_tile",
    "done_mask",
    "mark_complete",
    "publish",
    "read_attrs",
    "summary_path",
    "write_summary",
]

DONE = "done"
_PACKAGES = ("walkbasin", "numpy", "numba", "scipy", "dask", "distributed", "xarray", "zarr", "hydra-core")


class StoreError(RuntimeError):
    """A store that cannot be used (incomplete, foreign key, locked too long)."""


def store_path(root: str, stage: str, key: str, gamma: float | None) -> str:
    """``<root>/store/<stage>/gamma=<g>-<hash8>.zarr`` (``<hash8>.zarr`` for stages over all gammas)."""
    name = f"{key[:8]}.zarr" if gamma is None else f"gamma={float(gamma):g}-{key[:8]}.zarr"
    return os.path.join(root, "store", stage, name)


def _versions() -> str:
    out = {}
    for p in _PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return json.dumps(out, sort_keys=True)


def provenance(stage: str, gamma, config_yaml: str, key: str, code: str) -> dict:
    """The attrs every store carries (data contract): what was read, its hash, code and versions."""
    return {
        "stage": stage,
        "gamma": float(gamma) if gamma is not None else "all",
        "config_yaml": config_yaml,
        "config_sha256": hashlib.sha256(config_yaml.encode()).hexdigest(),
        "cache_key": key,
        "code_version": code,
        "package_versions": _versions(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "schema_version": SCHEMA_VERSION,
        "complete": False,
    }


def read_attrs(path: str) -> dict | None:
    """Root attrs of the store at ``path`` (None where there is no readable store)."""
    import zarr

    if not os.path.exists(os.path.join(path, ".zattrs")):
        return None
    try:
        return dict(zarr.open_group(path, mode="r", zarr_format=2).attrs)
    except Exception:  # a torn or foreign directory: treated as absent-and-untrusted
        return {}


def status(path: str, key: str) -> str:
    """``"missing"``, ``"complete"``, ``"partial"`` (same key, some tiles missing) or ``"mismatch"``."""
    attrs = read_attrs(path)
    if attrs is None:
        return "mismatch" if os.path.exists(path) else "missing"
    if attrs.get("cache_key") != key or attrs.get("schema_version") != SCHEMA_VERSION:
        return "mismatch"
    return "complete" if attrs.get("complete") is True else "partial"


def remove(path: str) -> None:
    """Delete a store that must not be reused (foreign key, old schema, torn template)."""
    shutil.rmtree(path, ignore_errors=True)


def remove_temps(path: str) -> None:
    """Delete ``<path>.tmp-*`` left by writers that died (call only while holding the store's lock)."""
    import glob

    for tmp in glob.glob(glob.escape(path) + ".tmp-*"):
        remove(tmp)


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


def _break_if_stale(lock_path: str) -> None:
    try:
        with open(lock_path) as f:
            host, pid = f.read().split()
    except (FileNotFoundError, ValueError):
        return  # vanished, or being written right now: look again next poll
    if host == socket.gethostname() and not _pid_alive(int(pid)):
        # Move it aside first so that two breakers cannot both delete a fresh lock.
        aside = f"{lock_path}.stale-{uuid.uuid4().hex[:8]}"
        with contextlib.suppress(FileNotFoundError):
            os.rename(lock_path, aside)
            os.remove(aside)


def _tmp_path(path: str) -> str:
    return f"{path}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def _rename_into_place(tmp: str, path: str) -> None:
    if os.path.exists(path):
        remove(path)
    os.rename(tmp, path)


def create_template(path: str, template, n_tiles: tuple[int, int]) -> None:
    """Write ``template`` (an xarray Dataset whose data variables are dask arrays chunked by tile)
    without computing it, plus an all-False ``done`` mask of ``n_tiles``; atomically (temp + rename)."""
    import dask.array as da

    ds = template.copy()
    ds[DONE] = (("tile_y", "tile_x"), da.zeros(n_tiles, dtype=bool, chunks=(1, 1)))
    ds[DONE].attrs.update(long_name="tile written (crash-safe resume marker)", units="1")
    tmp = _tmp_path(path)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    try:
        ds.to_zarr(tmp, mode="w", compute=False, consolidated=True, zarr_format=2)
        _rename_into_place(tmp, path)
    finally:
        remove(tmp)


def write_tile(path: str, tile_ds, region: dict, tile_index: tuple[int, int]) -> None:
    """Write one tile's data into its region, then (only then) its ``done`` element."""
    import xarray as xr

    tile_ds.to_zarr(path, region=region, mode="r+", consolidated=False, zarr_format=2)
    i, j = tile_index
    mark = xr.Dataset({DONE: (("tile_y", "tile_x"), np.ones((1, 1), dtype=bool))})
    mark.to_zarr(
        path,
        region={"tile_y": slice(i, i + 1), "tile_x": slice(j, j + 1)},
        mode="r+",
        consolidated=False,
        zarr_format=2,
    )


def done_mask(path: str) -> np.ndarray:
    """The ``done`` mask of a tiled store (True where the tile's data is in)."""
    import zarr

    return np.asarray(zarr.open_array(os.path.join(path, DONE), mode="r", zarr_format=2)[:], dtype=bool)


def mark_complete(path: str) -> None:
    """Set ``complete=True`` (after checking every tile is done) and re-consolidate the metadata."""
    import zarr

    if not done_mask(path).all():
        raise StoreError(f"store {path} has tiles missing; not marking it complete")
    g = zarr.open_group(path, mode="r+", zarr_format=2)
    g.attrs["complete"] = True
    zarr.consolidate_metadata(path, zarr_format=2)


def publish(path: str, ds) -> None:
    """Write a whole (small, in-memory) dataset as a complete store: temp dir, then rename."""
    ds = ds.copy()
    ds.attrs["complete"] = True
    tmp = _tmp_path(path)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    try:
        ds.to_zarr(tmp, mode="w", consolidated=True, zarr_format=2)
        _rename_into_place(tmp, path)
    finally:
        remove(tmp)


def summary_path(path: str) -> str:
    """``<store>.summary.json``: the small JSON summary some stages write next to their store."""
    return path[: -len(".zarr")] + ".summary.json" if path.endswith(".zarr") else path + ".summary.json"


def write_summary(path: str, summary: dict) -> str:
    """Write ``summary`` as JSON next to the store (temp file + rename)."""
    out = summary_path(path)
    tmp = f"{out}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=2, sort_keys=True, default=float)
    os.replace(tmp, out)
    return out
