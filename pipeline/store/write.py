"""Writing stores: the template, tiles, completion, whole stores, and removal.

Life of a tiled store (docs/caching.md):

1. :func:`create_template` writes metadata, coordinates, attrs (``complete=False``) and an all-False
   ``done`` mask (one element per tile, one zarr chunk each) into ``<path>.tmp-<pid>-<rand>`` and
   renames it into place: a crash while it is being written leaves only a temp dir nobody trusts.
2. Each tile task writes its data into its region (what ``to_zarr(region=...)`` would), then its own
   element of ``done``. A tile is exactly one chunk of every variable, so writers never share a
   chunk, and a tile that was killed half way has no ``done`` mark and is simply written again.
3. :func:`mark_complete` sets ``complete=True`` once every ``done`` element is True.

Small stages are written whole by :func:`publish` (temp dir, ``complete=True``, rename). Stores use
zarr format 2 with consolidated metadata, so ``xarray.open_zarr(path)`` opens them quickly and
without warnings. At an fsspec URL there is no atomic rename: templates and whole stores are written
in place (``complete`` and the checksums come last, so a torn one is never trusted and is rebuilt).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil

import numpy as np

from . import faults
from .checksums import (
    CHECKSUM,
    DONE,
    array_sums,
    check_tiles,
    digest,
    group,
    read_array,
    tile_sum,
    tile_vars,
    tiles_digest,
)
from .chunks import chunk_key, consolidated, encode_chunk, is_empty, put_chunks, refresh_root_attrs
from .errors import DamagedTiles, StoreError
from .metadata import seal
from .paths import fs, is_url, summary_path, tmp_path

__all__ = [
    "create_template",
    "template_dataset",
    "write_tile",
    "reopen",
    "mark_complete",
    "publish",
    "remove",
    "remove_temps",
    "write_summary",
]


def remove(path: str) -> None:
    """Delete a store that must not be reused (foreign key, old schema, torn template)."""
    if is_url(path):
        f, p = fs(path)
        if f.exists(p):
            f.rm(p, recursive=True)
        return
    shutil.rmtree(path, ignore_errors=True)


def remove_temps(path: str) -> None:
    """Delete ``<path>.tmp-*`` left by writers that died (call only while holding the store's lock)."""
    if is_url(path):
        return  # written in place there: no temps
    import glob

    for tmp in glob.glob(glob.escape(path) + ".tmp-*"):
        remove(tmp)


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
        faults.kill_at(fault_point)
        return
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    tmp = tmp_path(path)
    try:
        yield tmp
        zarr.consolidate_metadata(tmp, zarr_format=2)
        faults.kill_at(fault_point)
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
    loop, where xarray's ``to_zarr(compute=False)`` goes array by array (tests/test_store.py checks
    that the result is the same)."""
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
            asyncio.gather(*(asyncio.to_thread(digest, v) for _, v in fixed)),
            asyncio.gather(*(a.setitem(Ellipsis, v) for a, v in fixed)),
        )
        sums = {a.basename: d.hex() for (a, _), d in zip(fixed, digests, strict=True)}
        await group.update_attributes({"checksums": dict(sorted(sums.items()))})

    sync(build())
    seal(group(tmp, "r+"), tmp)  # the template's metadata and provenance are final now


def write_tile(path: str, tile_ds, region: dict, tile_index: tuple[int, int]) -> None:
    """Write one tile's data -- exactly one chunk of each of its variables -- with the checksums of
    the values written, then (only then) set its ``done`` element. Each chunk is encoded with its
    array's codecs and written directly (:mod:`pipeline.store.chunks`), the data and checksums in
    one batch, the ``done`` mark after."""
    faults.maybe_enospc(path)
    i, j = tile_index
    cons = consolidated(path)  # written with the template, unchanged until completion
    meta = {k[: -len("/.zarray")]: v for k, v in cons.items() if k.endswith("/.zarray")}
    names = json.loads(cons[f"{CHECKSUM}/.zattrs"]["variables"])
    batch, empty, sums = {}, [], []
    for name in names:
        var = tile_ds[name]
        values = np.asarray(var.values).astype(np.dtype(meta[name]["dtype"]), copy=False)
        sums.append(tile_sum(values))
        index = [region[d].start // c for d, c in zip(var.dims, meta[name]["chunks"], strict=True)]
        key = chunk_key(name, meta[name], index)
        if is_empty(meta[name], values) and not is_url(path):
            empty.append(key)
        else:
            batch[key] = encode_chunk(meta[name], values)
    nvar = len(names)
    batch[chunk_key(CHECKSUM, meta[CHECKSUM], (i, j, 0))] = encode_chunk(
        meta[CHECKSUM], np.array(sums, dtype=np.uint64).reshape(1, 1, nvar)
    )
    # Not read back: the writes raise on failure, and every later check (cache hit, reader,
    # resume) re-reads and compares.
    put_chunks(path, batch, empty)
    faults.kill_at("tile")
    put_chunks(path, {chunk_key(DONE, meta[DONE], (i, j)): encode_chunk(meta[DONE], np.ones((1, 1), bool))})


def reopen(path: str, tiles) -> None:
    """Clear the ``done`` marks of ``tiles`` and set ``complete=False`` (damaged tiles are recomputed)."""

    g = group(path, "r+")
    changing = {*tile_vars(g), DONE, CHECKSUM}
    sums = {k: v for k, v in dict(g.attrs.get("checksums") or {}).items() if k not in changing}
    g.attrs.update({"complete": False, "checksums": sums})  # first: never complete with stale sums
    refresh_root_attrs(path)  # the arrays' metadata is unchanged
    for i, j in tiles:
        g[DONE][i, j] = False


def mark_complete(path: str, *, verify: bool = True) -> None:
    """Set ``complete=True`` and the ``checksums`` of every array once every tile is done; then
    re-consolidate the metadata.

    The tiled variables' checksums come from ``tile_checksum`` (:func:`tiles_digest`), which each
    tile task filled from the values it wrote. With ``verify``, every done tile is first read again
    and checked against it: :class:`DamagedTiles` (after clearing their ``done`` marks) where a
    tile's data differ. The runner passes ``verify=False`` (it checked resumed tiles with
    :func:`bad_tiles`; every later cache check and reader re-reads the data): no read of the data.
    Both metadata writes are atomic (zarr writes a temp file and renames it); readers go by the
    consolidated metadata, which says complete only after the last one.
    """

    try:
        g = group(path, "r+")
        done = read_array(g[DONE])
    except Exception:
        done = None
    if done is None or not done.all():
        raise StoreError(f"store {path} has tiles missing; not marking it complete")
    try:
        bad = check_tiles(g) if verify else []
        names = tile_vars(g)
        tile_sums = read_array(g[CHECKSUM])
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
    sums.update({name: tiles_digest(tile_sums[..., k]) for k, name in enumerate(names)})
    sums.update({DONE: digest(done).hex(), CHECKSUM: digest(tile_sums).hex()})  # as read just now
    sums.update(array_sums(g, sorted(n for n, _ in g.arrays() if n not in sums)))
    sums = dict(sorted(sums.items()))
    faults.kill_at("complete")
    # The one step that completes the store: zarr and xarray read the root attrs from .zattrs
    # (written atomically); .zmetadata (the arrays' metadata, unchanged here) is refreshed after.
    g.attrs.update({"checksums": sums, "complete": True})
    faults.kill_at("consolidate")
    refresh_root_attrs(path)  # the arrays' metadata is unchanged


def publish(path: str, ds, summary: dict | None = None) -> None:
    """Write a whole (small, in-memory) dataset as a complete store: temp dir, then rename; its
    ``summary`` (a dict) first, as JSON next to it, so that a published store always has it (sealed
    with the store: :func:`pipeline.store.metadata.seal`)."""
    text = write_summary(path, summary) if summary is not None else None
    ds = ds.copy()
    # Complete only with its checksums, in the last metadata write (what matters where a URL store
    # is written in place; in a temp dir it is just as true).
    ds.attrs["complete"] = False
    with _staged(path, "publish") as tmp:
        ds.to_zarr(tmp, mode="w", consolidated=False, zarr_format=2)
        g = group(tmp, "r+")
        seal(g, tmp, summary=text)
        g.attrs.update({"checksums": array_sums(g, sorted(n for n, _ in g.arrays())), "complete": True})


def write_summary(path: str, summary: dict) -> str:
    """Write ``summary`` as JSON next to the store (temp file + rename); returns the text written."""
    out = summary_path(path)
    text = json.dumps(summary, indent=2, sort_keys=True, default=float)
    if is_url(out):
        f, p = fs(out)
        with f.open(p, "w") as fh:
            fh.write(text)
        return text
    tmp = f"{out}.tmp-{os.getpid()}"
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, out)
    return text
