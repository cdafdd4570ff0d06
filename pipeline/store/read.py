"""Reading stores: root attrs, one variable, a store's state against a key, the ``done`` mask."""

from __future__ import annotations

import os

import numpy as np

from .checksums import DONE, damage, group, read_array, tilewise
from .errors import DamagedStore, IncompleteStore
from .keys import SCHEMA_VERSION
from .paths import exists

__all__ = ["read_attrs", "read_variable", "status", "done_mask", "open_checked", "open_dataset"]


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
        return read_array(group(path)[name])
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


def done_mask(path: str) -> np.ndarray:
    """The ``done`` mask of a tiled store (True where the tile's data is in; an unreadable chunk of
    the mask reads as False: that tile is simply computed again)."""
    g = group(path)
    return np.asarray(tilewise(g[DONE], g[DONE].shape, False), dtype=bool)


def open_dataset(path: str):
    """``xarray.open_zarr(path)``: a store the caller has just checked (or made)."""
    import xarray as xr

    return xr.open_zarr(path)


def open_checked(path: str, *, verify: bool = True):
    """Open a store with ``xarray.open_zarr``, refusing (:class:`IncompleteStore`,
    :class:`DamagedStore`) one that is missing, not complete, of another schema version, or
    (``verify``: every array re-hashed) whose data no longer match the checksums recorded when it
    was completed (a truncated, garbled or deleted chunk)."""
    attrs = read_attrs(path)
    if attrs is None or not exists(path):
        raise IncompleteStore(f"no store at {path}: run `python -m pipeline` with the same overrides first")
    if attrs.get("complete") is not True:
        raise IncompleteStore(
            f"store {path} is incomplete (a run is going on or was interrupted): rerun the same "
            "`python -m pipeline` command to finish it"
        )
    if attrs.get("schema_version") != SCHEMA_VERSION:
        raise DamagedStore(
            f"store {path} has schema version {attrs.get('schema_version')!r}, this code reads "
            f"{SCHEMA_VERSION}: rerun the `python -m pipeline` command that made it to rebuild it"
        )
    why = damage(path) if verify else None
    if why is not None:
        raise DamagedStore(
            f"store {path} is damaged ({why}): rerun the same `python -m pipeline` command to recompute it"
        )
    return open_dataset(path)
