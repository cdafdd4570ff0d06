"""Reading stores: root attrs, one variable, a store's state against a key, the ``done`` mask."""

from __future__ import annotations

import os

import numpy as np

from .checksums import DONE, damage, group, read_array, tilewise
from .errors import DamagedStore, IncompleteStore
from .keys import SCHEMA_VERSION
from .paths import exists

__all__ = ["read_attrs", "read_variable", "check", "status", "done_mask", "open_checked", "open_dataset"]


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


def check(
    path: str, key: str | None = None, code: str | None = None, *, verify: bool = True
) -> tuple[str, str]:
    """``(state, why)`` of the store at ``path``: ``"missing"``; ``"mismatch"`` (torn, another schema
    version, or -- when given -- another ``key`` or ``code`` version); ``"partial"`` (not complete);
    ``"damaged"`` (complete, but with ``verify`` its data, metadata, root attrs or summary no longer
    match what it recorded: :func:`~pipeline.store.checksums.damage`); ``"complete"``. ``why`` says
    what is wrong ("" when complete). The runner and :func:`open_checked` both decide by it."""
    attrs = read_attrs(path)
    if attrs is None:
        return ("mismatch", "no readable store there") if exists(path) else ("missing", "no store there")
    if attrs.get("schema_version") != SCHEMA_VERSION:
        return "mismatch", f"schema version {attrs.get('schema_version')!r}, this code reads {SCHEMA_VERSION}"
    if key is not None and attrs.get("cache_key") != key:
        return "mismatch", "it was computed for another configuration (its cache_key differs)"
    if code is not None and attrs.get("code_version") != code:
        return "mismatch", "it was computed by another code version"
    if attrs.get("complete") is not True:
        return "partial", "it is incomplete (a run is going on or was interrupted)"
    why = damage(path) if verify else None
    if why is not None:
        return "damaged", why
    return "complete", ""


def status(path: str, key: str | None = None, code: str | None = None, *, verify: bool = True) -> str:
    """The state of :func:`check` alone."""
    return check(path, key, code, verify=verify)[0]


def done_mask(path: str) -> np.ndarray:
    """The ``done`` mask of a tiled store (True where the tile's data is in; an unreadable chunk of
    the mask reads as False: that tile is simply computed again)."""
    g = group(path)
    return np.asarray(tilewise(g[DONE], g[DONE].shape, False), dtype=bool)


def open_dataset(path: str):
    """``xarray.open_zarr(path)``: a store the caller has just checked (or made)."""
    import xarray as xr

    return xr.open_zarr(path)


def open_checked(path: str, key: str | None = None, code: str | None = None, *, verify: bool = True):
    """Open a store with ``xarray.open_zarr`` after :func:`check` (the runner's own test): refuse
    with :class:`IncompleteStore` one that is missing or not complete, with :class:`DamagedStore`
    one of another schema, key or code version, or (``verify``: everything re-hashed) whose data,
    metadata, root attrs or summary no longer match what it recorded."""
    state, why = check(path, key, code, verify=verify)
    if state == "missing":
        raise IncompleteStore(f"no store at {path}: run `python -m pipeline` with the same overrides first")
    if state == "partial":
        raise IncompleteStore(
            f"store {path}: {why}: rerun the same `python -m pipeline` command to finish it"
        )
    if state != "complete":
        raise DamagedStore(
            f"store {path} cannot be used ({why}): rerun the `python -m pipeline` command that makes it"
        )
    return open_dataset(path)
