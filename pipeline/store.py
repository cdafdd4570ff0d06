"""Zarr stores of the data contract: naming, provenance, template-then-region writes, crash safety.

Life of a tiled store (see README, "Caching and resumption"):

1. :func:`create_template` writes metadata, coordinates, attrs (``complete=False``) and an all-False
   ``done`` mask (one element per tile, one zarr chunk each) into ``<path>.tmp-<pid>-<rand>`` and
   renames it into place: a crash while it is being written leaves only a temp dir nobody trusts.
2. Each tile task writes its data into its region (what ``to_zarr(region=...)`` would), then its own
   element of ``done``.
   A tile is exactly one chunk of every variable, so writers never share a chunk, and a tile that
   was killed half way has no ``done`` mark and is simply written again.
3. :func:`mark_complete` sets ``complete=True`` once every ``done`` element is True.

Damage detection (README, "Reliability"): each tile task records the first 64 bits of the sha256
of every variable's values as written (cast to the stored dtype) in ``tile_checksum`` before its
``done`` mark; the template records ``checksums`` (full sha256 per array) of its coordinates, and
completion records them for every array (for a tiled variable: the sha256 of its tile checksums,
so completion reads no data). :func:`status` re-hashes a complete store (a truncated,
undecodable or deleted chunk changes the decoded values: a deleted chunk reads as fill_value) and
says ``"damaged"``; :func:`bad_tiles` finds which tiles to recompute.

Small stages are written whole by :func:`publish` (temp dir, ``complete=True``, rename).
Two processes on the same store are serialised by :func:`lock` (a ``<path>.lock`` file created
with ``O_CREAT | O_EXCL``; a lock whose process has died on this host is broken).

Stores use zarr format 2 with consolidated metadata, so ``xarray.open_zarr(path)`` opens them
quickly and without warnings.

At an fsspec URL (:func:`is_url`: ``s3://``, ``gs://``, ``memory://``...) there is neither an atomic
rename nor ``O_EXCL``: templates and whole stores are written in place (``complete`` and the
checksums come last, so a torn one is never trusted and is rebuilt), there are no temp dirs, and
:func:`lock` does not lock (one writer per store is the user's to arrange there).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import functools
import hashlib
import json
import os
import shutil
import signal
import socket
import threading
import time
import uuid
from importlib import metadata

import numpy as np

from .cache import SCHEMA_VERSION

__all__ = [
    "DONE",
    "CHECKSUM",
    "KILL_AT_ENV",
    "ENOSPC_ENV",
    "StoreError",
    "DamagedTiles",
    "damage",
    "bad_tiles",
    "reopen",
    "is_tiled",
    "clear_stale_lock",
    "store_path",
    "provenance",
    "status",
    "lock",
    "remove",
    "remove_temps",
    "create_template",
    "template_dataset",
    "write_tile",
    "done_mask",
    "mark_complete",
    "publish",
    "read_attrs",
    "read_variable",
    "summary_path",
    "write_summary",
]

DONE = "done"
CHECKSUM = "tile_checksum"

# Test hooks (fault injection): SIGKILL this process at a named point ("template": template written
# in its temp dir, not renamed; "tile": a tile's data written, no checksum/done mark yet; "complete":
# every tile done and verified, complete=True not yet written; "consolidate": complete=True written
# to .zattrs, .zmetadata not refreshed; "publish": a whole store written, not renamed),
# or raise ENOSPC from the tile writer after that many tiles (a full disk).
KILL_AT_ENV = "WALKBASIN_TEST_KILL_AT"
ENOSPC_ENV = "WALKBASIN_TEST_ENOSPC_AFTER_TILES"
_enospc_count = 0
_enospc_lock = threading.Lock()


def _fault(point: str) -> None:
    if os.environ.get(KILL_AT_ENV) == point:
        os.kill(os.getpid(), signal.SIGKILL)


def _maybe_enospc(path: str) -> None:
    global _enospc_count
    limit = os.environ.get(ENOSPC_ENV)
    if not limit:
        return
    with _enospc_lock:
        _enospc_count += 1
        if _enospc_count > int(limit):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), path)


_PACKAGES = ("walkbasin", "numpy", "numba", "scipy", "dask", "distributed", "xarray", "zarr", "hydra-core")


class StoreError(RuntimeError):
    """A store that cannot be used (incomplete, foreign key, locked too long)."""


class DamagedTiles(StoreError):
    """Tiles whose stored data no longer match their checksums (their ``done`` marks were cleared)."""

    def __init__(self, path: str, tiles):
        self.tiles = sorted(tiles)
        super().__init__(f"store {path}: {len(self.tiles)} tiles damaged, their done marks were cleared")


# ---- checksums --------------------------------------------------------------------------------


def _digest(a) -> bytes:
    """sha256 of an array's decoded values (dtype, shape and bytes; object arrays by their text)."""
    a = np.asarray(a)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    if a.dtype.kind == "O":
        h.update("\0".join(map(repr, a.ravel().tolist())).encode())
    else:
        h.update(np.ascontiguousarray(a))  # its buffer: the same bytes as tobytes(), not copied
    return h.digest()


def _tile_sum(a) -> int:
    return int.from_bytes(_digest(a)[:8], "little")


def _group(path: str, mode: str = "r"):
    import zarr

    # Not the consolidated metadata: the arrays' own, so that what is checked is what is stored.
    return zarr.open_group(path, mode=mode, zarr_format=2, use_consolidated=False)


def _read(arr):
    """All values of a zarr array, or None where a chunk cannot be read or decoded."""
    try:
        return np.asarray(arr[...])
    except Exception:  # a truncated or garbled chunk: zarr/numcodecs raise various types
        return None


def _array_sums(g, names) -> dict:
    """Checksum of each array in ``names`` from its stored values: the sha256 of its decoded values,
    or for a tiled variable of a tiled store :func:`_tiles_digest` of its tiles' checksums."""
    tiled = _tiled_vars(g)
    out = {}
    for name in names:
        a = _read(g[name])
        if a is None:
            out[name] = "unreadable"
        elif name in tiled:
            out[name] = _tiles_digest(_tile_sums(g, name, a, g[DONE].shape))
        else:
            out[name] = _digest(a).hex()
    return out


def _tile_sums(g, name, full, n_tiles) -> np.ndarray:
    """``_tile_sum`` of every tile of variable ``name`` (``full``: its values), as uint64 ``n_tiles``."""
    sums = np.zeros(n_tiles, dtype="uint64")
    for ij, sel in _tile_windows(g, name, n_tiles):
        sums[ij] = _tile_sum(full[sel])
    return sums


def _tiles_digest(tile_sums) -> str:
    """A tiled variable's checksum: sha256 of its per-tile checksums (``tile_checksum[..., k]``),
    so that completion derives it from what the tile tasks recorded, without reading the data
    again; :func:`damage` recomputes it from the data."""
    return "tiles:" + _digest(np.asarray(tile_sums, dtype="uint64")).hex()


def _tiled_vars(g) -> set[str]:
    try:
        return set(_tile_vars(g)) if DONE in g and CHECKSUM in g else set()
    except Exception:
        return set()


def _dims(arr) -> list:
    return list(arr.attrs.get("_ARRAY_DIMENSIONS", []))


def _tile_vars(g) -> list[str]:
    return json.loads(g[CHECKSUM].attrs["variables"])


def is_tiled(path: str) -> bool:
    """A tiled store's template is there (``done`` and ``tile_checksum`` arrays readable)."""
    try:
        g = _group(path)
        return DONE in g and CHECKSUM in g and bool(_tile_vars(g))
    except Exception:
        return False


def _tile_windows(g, name, n_tiles):
    arr = g[name]
    dims = _dims(arr)
    cy, cx = arr.chunks[-2:]
    for i in range(n_tiles[0]):
        for j in range(n_tiles[1]):
            sel = tuple(
                slice(i * cy, (i + 1) * cy)
                if k == len(dims) - 2
                else slice(j * cx, (j + 1) * cx)
                if k == len(dims) - 1
                else slice(None)
                for k in range(len(dims))
            )
            yield (i, j), sel


def _tilewise(arr, n_tiles, fill):
    """``arr`` (one chunk per tile) read tile by tile; an unreadable chunk reads as ``fill``."""
    a = _read(arr)
    if a is not None:
        return a
    out = np.full(n_tiles + tuple(arr.shape[2:]), fill, dtype=arr.dtype)
    for i in range(n_tiles[0]):
        for j in range(n_tiles[1]):
            with contextlib.suppress(Exception):
                out[i, j] = arr[i, j]
    return out


def bad_tiles(path: str) -> list[tuple[int, int]] | None:
    """Tiles marked done whose stored data do not match their ``tile_checksum`` (or do not decode);
    None where the arrays' metadata cannot be read (the store must be rebuilt)."""
    try:
        return _bad_tiles(path)
    except Exception:  # garbled .zarray/.zattrs of an array, a missing array
        return None


def _bad_tiles(path: str) -> list[tuple[int, int]]:
    return _check_tiles(_group(path))


def _check_tiles(g) -> list[tuple[int, int]]:
    """Done tiles whose stored data do not match their ``tile_checksum``."""
    done = _tilewise(g[DONE], g[DONE].shape, False).astype(bool)
    n_tiles = done.shape
    sums = _tilewise(g[CHECKSUM], n_tiles, 0)
    bad = set()
    for k, name in enumerate(_tile_vars(g)):
        arr = g[name]
        full = _read(arr)
        if full is not None:
            differs = done & (_tile_sums(g, name, full, n_tiles) != np.asarray(sums[..., k], dtype="uint64"))
            bad.update((int(i), int(j)) for i, j in zip(*differs.nonzero(), strict=True))
            continue
        # A chunk does not decode: read tile by tile to find which.
        for ij, sel in _tile_windows(g, name, n_tiles):
            if not done[ij] or ij in bad:
                continue
            try:
                tile = np.asarray(arr[sel])
            except Exception:
                bad.add(ij)
                continue
            if _tile_sum(tile) != int(sums[ij][k]):
                bad.add(ij)
    return sorted(bad)


def damage_outside_tiles(path: str, *, marks: bool = True) -> str | None:
    """Like :func:`damage`, for the arrays of a tiled store that tiles do not rewrite (coordinates,
    and with ``marks`` also ``done`` and ``tile_checksum``): damage there means rebuilding, not
    recomputing a few tiles. A partial store is checked with ``marks=False``."""
    try:
        g = _group(path)
        skip = set(_tile_vars(g)) | (set() if marks else {DONE, CHECKSUM})
        recorded = dict(g.attrs).get("checksums")
        if not isinstance(recorded, dict):
            return "no checksums recorded"
        names = sorted(n for n, _ in g.arrays() if n not in skip)
    except Exception as exc:
        return f"metadata unreadable ({type(exc).__name__})"
    if any(n not in recorded for n in names):
        return "arrays without checksums"
    for name, digest in _array_sums(g, names).items():
        if digest != recorded[name]:
            return f"array {name!r}: checksum mismatch"
    return None


def damage(path: str) -> str | None:
    """Why a store's arrays no longer match the ``checksums`` it recorded (None: they all match).

    A complete store must have a checksum for every array; a partial one for those it has so far.
    """
    try:
        g = _group(path)
        attrs = dict(g.attrs)
        names = sorted(n for n, _ in g.arrays())
    except Exception as exc:  # torn metadata
        return f"metadata unreadable ({type(exc).__name__})"
    recorded = attrs.get("checksums")
    if not isinstance(recorded, dict):
        return "no checksums recorded"
    if attrs.get("complete") is True and sorted(recorded) != names:
        missing = sorted(set(recorded) ^ set(names))
        return f"arrays {missing} missing or unexpected"
    got = _array_sums(g, [n for n in names if n in recorded])
    for name, digest in got.items():
        if digest != recorded[name]:
            why = "a chunk does not decode" if digest == "unreadable" else "checksum mismatch"
            return f"array {name!r}: {why}"
    return None


def is_url(path: str) -> bool:
    """True for an fsspec URL (``s3://bucket/walkbasin``, ``gs://...``, ``memory://...``): stores there
    are written in place, without the lock and the temp-and-rename of a POSIX file system (module
    docstring). ``file://`` roots are made plain paths by :func:`normalize_root` first."""
    return "://" in str(path)


def normalize_root(root: str) -> str:
    """``output.root`` as the runner uses it: an absolute local path (``file://`` stripped) or a URL."""
    if str(root).startswith("file://"):
        root = str(root)[len("file://") :]
    return str(root).rstrip("/") if is_url(root) else os.path.abspath(root)


def _fs(path: str):
    import fsspec

    return fsspec.core.url_to_fs(path)


def exists(path: str) -> bool:
    """Whether anything is at ``path`` (a local path or a URL)."""
    if is_url(path):
        fs, p = _fs(path)
        return fs.exists(p)
    return os.path.exists(path)


def store_path(root: str, stage: str, key: str, gamma: float | None) -> str:
    """``<root>/store/<stage>/gamma=<g>-<hash8>.zarr`` (``<hash8>.zarr`` for stages over all gammas)."""
    name = f"{key[:8]}.zarr" if gamma is None else f"gamma={float(gamma):g}-{key[:8]}.zarr"
    return os.path.join(root, "store", stage, name)  # "/"-joined: right for URLs too


@functools.cache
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

    if not exists(os.path.join(path, ".zattrs")):
        return None
    try:
        return dict(zarr.open_group(path, mode="r", zarr_format=2).attrs)
    except Exception:  # a torn or foreign directory: treated as absent-and-untrusted
        return {}


def read_variable(path: str, name: str) -> np.ndarray | None:
    """All values of variable ``name`` of the store at ``path`` (None where it cannot be read)."""
    if not exists(os.path.join(path, name, ".zarray")):
        return None
    try:
        return _read(_group(path)[name])
    except Exception:  # a torn or foreign directory: treated as absent
        return None


def status(path: str, key: str, code: str | None = None, *, verify: bool = True) -> str:
    """``"missing"``, ``"complete"``, ``"partial"`` (same key, some tiles missing), ``"mismatch"``
    (foreign key, other schema or code version, torn) or ``"damaged"`` (complete, but its data no
    longer match its checksums: see :func:`damage`; only checked with ``verify``)."""
    attrs = read_attrs(path)
    if attrs is None:
        return "mismatch" if exists(path) else "missing"
    if attrs.get("cache_key") != key or attrs.get("schema_version") != SCHEMA_VERSION:
        return "mismatch"
    if code is not None and attrs.get("code_version") != code:
        return "mismatch"
    if attrs.get("complete") is not True:
        return "partial"
    if verify and damage(path) is not None:
        return "damaged"
    return "complete"


def remove(path: str) -> None:
    """Delete a store that must not be reused (foreign key, old schema, torn template)."""
    if is_url(path):
        fs, p = _fs(path)
        if fs.exists(p):
            fs.rm(p, recursive=True)
        return
    shutil.rmtree(path, ignore_errors=True)


def remove_temps(path: str) -> None:
    """Delete ``<path>.tmp-*`` left by writers that died (call only while holding the store's lock)."""
    if is_url(path):
        return  # written in place there: no temps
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
    if is_url(path):
        # No O_EXCL on object stores: one writer per store is the user's to arrange there (README).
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


def _tmp_path(path: str) -> str:
    return f"{path}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"


@contextlib.contextmanager
def _staged(path: str, fault_point: str):
    """Write a store's metadata and arrays into the yielded location, then consolidate its
    metadata and put it in place: a temp dir renamed onto ``path`` on a file system (and removed
    if anything fails), ``path`` itself at a URL (no atomic rename there: a torn store lacks
    ``complete`` and its key or checksums, and is rebuilt)."""
    import zarr

    if is_url(path):
        remove(path)
        yield path
        zarr.consolidate_metadata(path, zarr_format=2)
        _fault(fault_point)
        return
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    tmp = _tmp_path(path)
    try:
        yield tmp
        zarr.consolidate_metadata(tmp, zarr_format=2)
        _fault(fault_point)
        if os.path.exists(path):
            remove(path)
        os.rename(tmp, path)
    finally:
        remove(tmp)


def create_template(path: str, template, n_tiles: tuple[int, int]) -> None:
    """Write ``template`` (an xarray Dataset whose data variables are dask arrays chunked by tile)
    without computing it, plus an all-False ``done`` mask of ``n_tiles``; atomically (temp + rename)."""
    ds = template_dataset(template, n_tiles)
    with _staged(path, "template") as tmp:
        _write_template(tmp, ds)


def template_dataset(template, n_tiles: tuple[int, int]):
    """``template`` with the ``done`` and ``tile_checksum`` variables of a tiled store (lazy, all
    zero): the dataset :func:`create_template` writes, as ``to_zarr(compute=False)`` would."""
    import dask.array as da

    ds = template.copy()
    names = sorted(ds.data_vars)
    ds[DONE] = (("tile_y", "tile_x"), da.zeros(n_tiles, dtype=bool, chunks=(1, 1)))
    ds[DONE].attrs.update(long_name="tile written (crash-safe resume marker)", units="1")
    ds[CHECKSUM] = (
        ("tile_y", "tile_x", "tile_var"),
        da.zeros((*n_tiles, len(names)), dtype="uint64", chunks=(1, 1, len(names))),
    )
    ds[CHECKSUM].attrs.update(
        long_name="first 64 bits of the sha256 of each variable's decoded tile values",
        units="1",
        variables=json.dumps(names),
    )
    return ds


_TEMPLATE_KINDS = "biuf"  # bool, integers, floats: what templates hold (checked by _template_arrays)


def _template_arrays(ds) -> list[tuple[str, dict, np.ndarray | None]]:
    """What xarray's ``to_zarr(compute=False, zarr_format=2)`` writes for each variable of ``ds``:
    ``(name, create_array keywords, values to write or None for a lazy variable)``.

    xarray's encoding of such a dataset, written out: the variable's attrs plus
    ``_ARRAY_DIMENSIONS``; on a data variable, ``coordinates`` naming (sorted) the non-dimension
    coordinates whose dims it has; fill value NaN for floats and none otherwise; a dask variable's
    chunks, zarr's own choice for a numpy one. tests/test_store.py checks that the metadata and the
    opened dataset are identical to xarray's for the stages' templates.
    """
    non_dim = [str(c) for c in ds.coords if c not in ds.dims]
    out = []
    for name, var in ds.variables.items():
        if var.dtype.kind not in _TEMPLATE_KINDS or var.encoding:  # an encoding xarray would apply
            raise ValueError(f"template variable {name!r}: only plain bool/int/float variables")
        if name in ds.data_vars and var.chunks is None:
            raise ValueError(f"template variable {name!r}: data variables are lazy (written by tiles)")
        attrs = dict(var.attrs)
        if name in ds.data_vars:
            attached = sorted(c for c in non_dim if set(ds[c].dims) <= set(var.dims))
            if attached:
                attrs["coordinates"] = " ".join(attached)
        attrs["_ARRAY_DIMENSIONS"] = [str(d) for d in var.dims]
        kw = {
            "shape": var.shape,
            "dtype": var.dtype,
            "chunks": tuple(c[0] for c in var.chunks) if var.chunks is not None else "auto",
            "fill_value": np.nan if var.dtype.kind == "f" else None,
            "attributes": attrs,
        }
        out.append((str(name), kw, None if var.chunks is not None else np.asarray(var.values)))
    return out


def _write_template(tmp: str, ds) -> None:
    """The template's metadata, coordinate values and attrs (with ``checksums`` of the coordinates:
    full sha256 of the values written, in the stored dtype) at ``tmp``, in one pass on zarr's event
    loop: xarray's ``to_zarr(compute=False)`` does the same array by array and took 0.10 s of the
    0.16 s of a 1024^2 steps template (13 arrays); this takes 0.05 s."""
    import asyncio

    import zarr.api.asynchronous as za
    from zarr.core.sync import sync

    arrays = _template_arrays(ds)
    attrs = {str(k): v for k, v in ds.attrs.items()}

    async def build():
        group = await za.open_group(tmp, mode="w", zarr_format=2, attributes=attrs)
        created = await asyncio.gather(*(group.create_array(n, **kw) for n, kw, _ in arrays))
        fixed = [
            (a, v.astype(a.dtype, copy=False))
            for a, (_, _, v) in zip(created, arrays, strict=True)
            if v is not None
        ]
        # hashing (hashlib releases the GIL) alongside the writes
        digests, _ = await asyncio.gather(
            asyncio.gather(*(asyncio.to_thread(_digest, v) for _, v in fixed)),
            asyncio.gather(*(a.setitem(Ellipsis, v) for a, v in fixed)),
        )
        sums = {a.basename: d.hex() for (a, _), d in zip(fixed, digests, strict=True)}
        await group.update_attributes({"checksums": dict(sorted(sums.items()))})

    sync(build())


def write_tile(path: str, tile_ds, region: dict, tile_index: tuple[int, int]) -> None:
    """Write one tile's data into its region with the checksums of the values written, then (only
    then) set its ``done`` element."""
    import asyncio

    import zarr.api.asynchronous as za
    from zarr.core.sync import sync

    _maybe_enospc(path)
    i, j = tile_index

    # On zarr's event loop, concurrently: one round trip per tile rather than one per variable.
    # The consolidated metadata (written with the template, unchanged until completion) saves
    # opening every array; the template fixed dtypes, fill values and chunks, so the values cast to
    # the stored dtype are exactly what an xarray region write would store.
    async def write_data():
        group = await za.open_group(path, mode="r+", zarr_format=2, use_consolidated=True)
        checksum = await group.getitem(CHECKSUM)
        names = json.loads(checksum.attrs["variables"])
        arrays = [await group.getitem(n) for n in names]
        values = [
            np.asarray(tile_ds[n].values).astype(a.dtype, copy=False)
            for n, a in zip(names, arrays, strict=True)
        ]
        # Not read back: the writes raise on failure, and every later check (cache hit, reader,
        # resume) re-reads and compares.
        sums = np.array([_tile_sum(v) for v in values], dtype=np.uint64)
        await asyncio.gather(
            *(
                a.setitem(tuple(region[d] for d in tile_ds[n].dims), v)
                for n, a, v in zip(names, arrays, values, strict=True)
            ),
            checksum.setitem((i, j, slice(None)), sums),
        )
        return await group.getitem(DONE)

    done = sync(write_data())
    _fault("tile")
    sync(done.setitem((i, j), True))


def reopen(path: str, tiles) -> None:
    """Clear the ``done`` marks of ``tiles`` and set ``complete=False`` (damaged tiles are recomputed)."""
    import zarr

    g = _group(path, "r+")
    changing = {*_tile_vars(g), DONE, CHECKSUM}
    sums = {k: v for k, v in dict(g.attrs.get("checksums") or {}).items() if k not in changing}
    g.attrs.update({"complete": False, "checksums": sums})  # first: never complete with stale sums
    zarr.consolidate_metadata(path, zarr_format=2)
    for i, j in tiles:
        g[DONE][i, j] = False


def done_mask(path: str) -> np.ndarray:
    """The ``done`` mask of a tiled store (True where the tile's data is in; an unreadable chunk of
    the mask reads as False: that tile is simply computed again)."""
    g = _group(path)
    return np.asarray(_tilewise(g[DONE], g[DONE].shape, False), dtype=bool)


def mark_complete(path: str, *, verify: bool = True) -> None:
    """Set ``complete=True`` and the ``checksums`` of every array once every tile is done; then
    re-consolidate the metadata.

    The tiled variables' checksums come from ``tile_checksum`` (:func:`_tiles_digest`), which each
    tile task filled from the values it wrote. With ``verify``, every done tile is first read again
    and checked against it: :class:`DamagedTiles` (after clearing their ``done`` marks) where a
    tile's data differ. The runner passes ``verify=False`` (it checked resumed tiles with
    :func:`bad_tiles`; every later cache check and reader re-reads the data): no read of the data.
    Both metadata writes are atomic (zarr writes a temp file and renames it); readers go by the
    consolidated metadata, which says complete only after the last one.
    """
    import zarr

    try:
        g = _group(path, "r+")
        done = _read(g[DONE])
    except Exception:
        done = None
    if done is None or not done.all():
        raise StoreError(f"store {path} has tiles missing; not marking it complete")
    try:
        bad = _check_tiles(g) if verify else []
        names = _tile_vars(g)
        tile_sums = _read(g[CHECKSUM])
    except Exception:  # garbled .zarray/.zattrs of an array, a missing array
        raise StoreError(
            f"store {path}: the arrays' metadata cannot be read; not marking it complete"
        ) from None
    if bad:
        reopen(path, bad)
        raise DamagedTiles(path, bad)
    if tile_sums is None:
        raise StoreError(f"store {path}: tile checksums unreadable; not marking it complete")
    # Coordinates were hashed when the template was written and are never written again (a store
    # whose coordinates are damaged is rebuilt, not completed); tiles and marks are hashed here.
    recorded = dict(g.attrs).get("checksums")
    recorded = recorded if isinstance(recorded, dict) else {}
    sums = {n: v for n, v in recorded.items() if n not in (*names, DONE, CHECKSUM)}
    sums.update({name: _tiles_digest(tile_sums[..., k]) for k, name in enumerate(names)})
    sums.update({DONE: _digest(done).hex(), CHECKSUM: _digest(tile_sums).hex()})  # as read just now
    sums.update(_array_sums(g, sorted(n for n, _ in g.arrays() if n not in sums)))
    sums = dict(sorted(sums.items()))
    _fault("complete")
    # The one step that completes the store: zarr and xarray read the root attrs from .zattrs
    # (written atomically); .zmetadata (the arrays' metadata, unchanged here) is refreshed after.
    g.attrs.update({"checksums": sums, "complete": True})
    _fault("consolidate")
    zarr.consolidate_metadata(path, zarr_format=2)


def publish(path: str, ds) -> None:
    """Write a whole (small, in-memory) dataset as a complete store: temp dir, then rename."""

    ds = ds.copy()
    # Complete only with its checksums, in the last metadata write (what matters where a URL store
    # is written in place; in a temp dir it is just as true).
    ds.attrs["complete"] = False
    with _staged(path, "publish") as tmp:
        ds.to_zarr(tmp, mode="w", consolidated=False, zarr_format=2)
        g = _group(tmp, "r+")
        g.attrs.update({"checksums": _array_sums(g, sorted(n for n, _ in g.arrays())), "complete": True})


def summary_path(path: str) -> str:
    """``<store>.summary.json``: the small JSON summary some stages write next to their store."""
    return path[: -len(".zarr")] + ".summary.json" if path.endswith(".zarr") else path + ".summary.json"


def write_summary(path: str, summary: dict) -> str:
    """Write ``summary`` as JSON next to the store (temp file + rename)."""
    out = summary_path(path)
    if is_url(out):
        fs, p = _fs(out)
        with fs.open(p, "w") as f:
            json.dump(summary, f, indent=2, sort_keys=True, default=float)
        return out
    tmp = f"{out}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(summary, f, indent=2, sort_keys=True, default=float)
    os.replace(tmp, out)
    return out
