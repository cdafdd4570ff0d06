"""Damage detection: checksums of every array as written, and where stored values no longer match.

Each tile task records the first 64 bits of the sha256 of every variable's values as written (cast to
the stored dtype) in ``tile_checksum`` before its ``done`` mark; the template records ``checksums``
(full sha256 per array) of its coordinates, and completion records them for every array (for a tiled
variable: the sha256 of its tile checksums, so completion reads no data). :func:`damage` re-hashes a
store (a truncated, undecodable or deleted chunk changes the decoded values: a deleted chunk reads as
fill_value); :func:`bad_tiles` finds which tiles to recompute.
"""

from __future__ import annotations

import contextlib
import hashlib
import json

import numpy as np

from .metadata import metadata_damage

__all__ = [
    "DONE",
    "CHECKSUM",
    "digest",
    "tile_sum",
    "tiles_digest",
    "array_sums",
    "group",
    "read_array",
    "tile_vars",
    "tilewise",
    "check_tiles",
    "bad_tiles",
    "damage",
    "damage_outside_tiles",
    "is_tiled",
]

DONE = "done"
CHECKSUM = "tile_checksum"


def digest(a) -> bytes:
    """sha256 of an array's decoded values (dtype, shape and bytes; object arrays by their text)."""
    a = np.asarray(a)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    if a.dtype.kind == "O":
        h.update("\0".join(map(repr, a.ravel().tolist())).encode())
    else:
        h.update(np.ascontiguousarray(a))  # its buffer: the same bytes as tobytes(), not copied
    return h.digest()


def tile_sum(a) -> int:
    return int.from_bytes(digest(a)[:8], "little")


def group(path: str, mode: str = "r"):
    import zarr

    # Not the consolidated metadata: the arrays' own, so that what is checked is what is stored.
    return zarr.open_group(path, mode=mode, zarr_format=2, use_consolidated=False)


def read_array(arr):
    """All values of a zarr array, or None where a chunk cannot be read or decoded."""
    try:
        return np.asarray(arr[...])
    except Exception:  # a truncated or garbled chunk: zarr/numcodecs raise various types
        return None


def array_sums(g, names) -> dict:
    """Checksum of each array in ``names`` from its stored values: the sha256 of its decoded values,
    or for a tiled variable of a tiled store :func:`tiles_digest` of its tiles' checksums."""
    tiled = _tiled_vars(g)
    out = {}
    for name in names:
        a = read_array(g[name])
        if a is None:
            out[name] = "unreadable"
        elif name in tiled:
            out[name] = tiles_digest(_tile_sums(g, name, a, g[DONE].shape))
        else:
            out[name] = digest(a).hex()
    return out


def _tile_sums(g, name, full, n_tiles) -> np.ndarray:
    """``_tile_sum`` of every tile of variable ``name`` (``full``: its values), as uint64 ``n_tiles``."""
    sums = np.zeros(n_tiles, dtype="uint64")
    for ij, sel in _tile_windows(g, name, n_tiles):
        sums[ij] = tile_sum(full[sel])
    return sums


def tiles_digest(tile_sums) -> str:
    """A tiled variable's checksum: sha256 of its per-tile checksums (``tile_checksum[..., k]``),
    so that completion derives it from what the tile tasks recorded, without reading the data
    again; :func:`damage` recomputes it from the data."""
    return "tiles:" + digest(np.asarray(tile_sums, dtype="uint64")).hex()


def _tiled_vars(g) -> set[str]:
    try:
        return set(tile_vars(g)) if DONE in g and CHECKSUM in g else set()
    except Exception:
        return set()


def _dims(arr) -> list:
    return list(arr.attrs.get("_ARRAY_DIMENSIONS", []))


def tile_vars(g) -> list[str]:
    return json.loads(g[CHECKSUM].attrs["variables"])


def is_tiled(path: str) -> bool:
    """A tiled store's template is there (``done`` and ``tile_checksum`` arrays readable)."""
    try:
        g = group(path)
        return DONE in g and CHECKSUM in g and bool(tile_vars(g))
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


def tilewise(arr, n_tiles, fill):
    """``arr`` (one chunk per tile) read tile by tile; an unreadable chunk reads as ``fill``."""
    a = read_array(arr)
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
    return check_tiles(group(path))


def check_tiles(g) -> list[tuple[int, int]]:
    """Done tiles whose stored data do not match their ``tile_checksum``."""
    done = tilewise(g[DONE], g[DONE].shape, False).astype(bool)
    n_tiles = done.shape
    sums = tilewise(g[CHECKSUM], n_tiles, 0)
    bad = set()
    for k, name in enumerate(tile_vars(g)):
        arr = g[name]
        full = read_array(arr)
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
            if tile_sum(tile) != int(sums[ij][k]):
                bad.add(ij)
    return sorted(bad)


def damage_outside_tiles(path: str, *, marks: bool = True) -> str | None:
    """Like :func:`damage`, for the arrays of a tiled store that tiles do not rewrite (coordinates,
    and with ``marks`` also ``done`` and ``tile_checksum``): damage there means rebuilding, not
    recomputing a few tiles. A partial store is checked with ``marks=False``. Changed metadata or root
    attrs (:func:`pipeline.store.metadata.metadata_damage`) count as outside: such a store is rebuilt."""
    why = metadata_damage(path)
    if why is not None:
        return why
    try:
        g = group(path)
        skip = set(tile_vars(g)) | (set() if marks else {DONE, CHECKSUM})
        recorded = dict(g.attrs).get("checksums")
        if not isinstance(recorded, dict):
            return "no checksums recorded"
        names = sorted(n for n, _ in g.arrays() if n not in skip)
    except Exception as exc:
        return f"metadata unreadable ({type(exc).__name__})"
    if any(n not in recorded for n in names):
        return "arrays without checksums"
    for name, digest in array_sums(g, names).items():
        if digest != recorded[name]:
            return f"array {name!r}: checksum mismatch"
    return None


def damage(path: str) -> str | None:
    """Why a store's arrays no longer match the ``checksums`` it recorded (None: they all match).

    A complete store must have a checksum for every array; a partial one for those it has so far. Its
    metadata, root attrs and summary are checked first (:mod:`pipeline.store.metadata`).
    """
    why = metadata_damage(path)
    if why is not None:
        return why
    try:
        g = group(path)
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
    got = array_sums(g, [n for n in names if n in recorded])
    for name, digest in got.items():
        if digest != recorded[name]:
            why = "a chunk does not decode" if digest == "unreadable" else "checksum mismatch"
            return f"array {name!r}: {why}"
    return None
