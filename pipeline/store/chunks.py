"""Writing whole chunks of a zarr (format 2) store directly: each chunk encoded with its array's own
codecs (numcodecs, from the array's metadata) and written under its key, all of a tile's chunks in
one batch.

Why not through zarr's array API: a tile is exactly one chunk of every variable, so the indexing,
partial-chunk merging and per-array object creation that ``Array.setitem`` does buys nothing here,
and it was most of a tile's cost beyond its kernel (``benchmarks/grid.py``, the per-tile cost). What
is written is the format's own: zarr reads these chunks as its own (tests/test_store.py reads the
tiles back through it).
"""

from __future__ import annotations

import json
import os

import numpy as np

from .paths import fs, is_url

__all__ = ["consolidated", "encode_chunk", "chunk_key", "is_empty", "put_chunks", "refresh_root_attrs"]


def consolidated(path: str) -> dict:
    """The store's consolidated metadata: ``{"<array>/.zarray": ..., "<array>/.zattrs": ..., ...}``."""
    if is_url(path):
        f, p = fs(path)
        f.invalidate_cache(p)  # a listing cached before the template was written would hide it
        with f.open(f"{p}/.zmetadata", "rb") as fh:
            return json.load(fh)["metadata"]
    with open(os.path.join(path, ".zmetadata"), "rb") as fh:
        return json.load(fh)["metadata"]


def _codec(config):
    import numcodecs

    return numcodecs.get_codec(dict(config)) if config else None


def encode_chunk(meta: dict, values) -> bytes:
    """The stored bytes of one whole chunk of an array with ``.zarray`` metadata ``meta``: the
    values cast to its dtype, in its order, through its filters and compressor. ValueError when
    ``values`` is not exactly one chunk."""
    a = np.asarray(values).astype(np.dtype(meta["dtype"]), copy=False)
    if list(a.shape) != list(meta["chunks"]):
        raise ValueError(f"a chunk of shape {meta['chunks']} was expected, got {list(a.shape)}")
    a = np.asfortranarray(a) if meta.get("order") == "F" else np.ascontiguousarray(a)
    for f in meta.get("filters") or []:
        a = _codec(f).encode(a)
    compressor = _codec(meta.get("compressor"))
    out = compressor.encode(a) if compressor is not None else np.ascontiguousarray(a).tobytes()
    return bytes(out)


def chunk_key(name: str, meta: dict, index) -> str:
    """The key of chunk ``index`` (one integer per dim) of array ``name``."""
    sep = meta.get("dimension_separator") or "."
    return f"{name}/{sep.join(str(int(i)) for i in index)}"


def is_empty(meta: dict, values) -> bool:
    """Whether a chunk holds only its array's fill value: zarr (``write_empty_chunks=False``, its
    default) stores no file for it, and a reader gets the fill value."""
    a = np.asarray(values)
    fill = meta.get("fill_value")
    if fill is None:
        return not np.any(a)
    if isinstance(fill, str) or (isinstance(fill, float) and np.isnan(fill)):  # "NaN", as zarr writes it
        return bool(np.all(np.isnan(a))) if str(fill).lower() == "nan" and a.dtype.kind == "f" else False
    return bool(np.all(a == fill))


def put_chunks(path: str, chunks: dict, empty=()) -> None:
    """Write ``{key: bytes}`` under the store at ``path`` and drop the chunks of ``empty`` keys (those
    that hold only the fill value: as zarr does, no file; a stale one from an earlier write would be
    read instead). One batch to an object store (empty chunks are written there, not looked up
    and deleted); plain file writes on a file system."""
    if is_url(path):
        f, p = fs(path)
        f.pipe({f"{p}/{k}": v for k, v in chunks.items()})
        return
    for key, data in chunks.items():
        with open(os.path.join(path, key), "wb") as fh:
            fh.write(data)
    for key in empty:
        try:
            os.remove(os.path.join(path, key))
        except FileNotFoundError:
            pass


def refresh_root_attrs(path: str) -> None:
    """Copy the store's root ``.zattrs`` into its consolidated metadata: all that consolidation
    changes when only the root attrs changed (completion, reopening). Written atomically (a temp
    file renamed) on a file system."""
    cons = {"metadata": consolidated(path), "zarr_consolidated_format": 1}
    if is_url(path):
        f, p = fs(path)
        with f.open(f"{p}/.zattrs", "rb") as fh:
            cons["metadata"][".zattrs"] = json.load(fh)
        f.pipe({f"{p}/.zmetadata": json.dumps(cons, indent=4, allow_nan=True).encode()})
        return
    with open(os.path.join(path, ".zattrs"), "rb") as fh:
        cons["metadata"][".zattrs"] = json.load(fh)
    tmp = os.path.join(path, f".zmetadata.tmp-{os.getpid()}")
    with open(tmp, "w") as fh:
        json.dump(cons, fh, indent=4, allow_nan=True)
    os.replace(tmp, os.path.join(path, ".zmetadata"))
