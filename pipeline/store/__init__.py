"""Zarr stores of the data contract, one module per concern.

- :mod:`~pipeline.store.paths`: where a store lives (local paths and fsspec URLs);
- :mod:`~pipeline.store.keys`: the key a store is cached under (what it was computed from);
- :mod:`~pipeline.store.provenance`: the attrs every store carries;
- :mod:`~pipeline.store.checksums`: what was written, and damage found by re-hashing;
- :mod:`~pipeline.store.metadata`: the seals of a store's metadata, root attrs and summary;
- :mod:`~pipeline.store.chunks`: a tile's chunks encoded and written directly;
- :mod:`~pipeline.store.lock`: one writer per store;
- :mod:`~pipeline.store.write`: template, tiles, completion, whole stores;
- :mod:`~pipeline.store.read`: attrs, variables, a store's state, opening it checked;
- :mod:`~pipeline.store.faults`: the fault-injection hooks of the crash-safety tests.
"""

from .checksums import CHECKSUM, DONE, bad_tiles, damage, damage_outside_tiles, is_tiled
from .errors import DamagedStore, DamagedTiles, IncompleteStore, StoreError
from .keys import SCHEMA_VERSION, artifact_key, canonical_json, code_version, select
from .lock import clear_stale_lock, lock
from .paths import exists, is_url, normalize_root, store_path, summary_path
from .provenance import PACKAGES, provenance, versions
from .read import check, done_mask, open_checked, open_dataset, read_attrs, read_variable, status
from .write import (
    create_template,
    mark_complete,
    publish,
    remove,
    remove_temps,
    reopen,
    template_dataset,
    write_summary,
    write_tile,
)

__all__ = [
    "check",
    "CHECKSUM",
    "DONE",
    "SCHEMA_VERSION",
    "PACKAGES",
    "StoreError",
    "DamagedTiles",
    "DamagedStore",
    "IncompleteStore",
    "open_checked",
    "open_dataset",
    "artifact_key",
    "bad_tiles",
    "canonical_json",
    "clear_stale_lock",
    "code_version",
    "create_template",
    "damage",
    "damage_outside_tiles",
    "done_mask",
    "exists",
    "is_tiled",
    "is_url",
    "lock",
    "mark_complete",
    "normalize_root",
    "provenance",
    "publish",
    "read_attrs",
    "read_variable",
    "remove",
    "remove_temps",
    "reopen",
    "select",
    "status",
    "store_path",
    "summary_path",
    "template_dataset",
    "versions",
    "write_summary",
    "write_tile",
]
