"""The provenance every store carries (data contract): what was read, its hash, code and versions."""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import json
import os
from importlib import metadata

from .keys import SCHEMA_VERSION

__all__ = ["PACKAGES", "versions", "provenance"]

# The distributions whose versions a result depends on (stored with every store, printed by
# ``walkbasin --version``).
PACKAGES = ("walkbasin", "numpy", "numba", "scipy", "dask", "distributed", "xarray", "zarr", "hydra-core")


@functools.cache
def versions() -> dict:
    """``{package: version}`` of :data:`PACKAGES` ("not installed" where missing)."""
    out = {}
    for p in PACKAGES:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def provenance(
    stage: str, gamma, config_yaml: str, key: str, code: str, inputs: dict | None = None, model=None
) -> dict:
    """The attrs every store carries (data contract): what was read, its hash, code and versions.

    ``model`` (a ``walker.models.Model``; None: the paper's) gives the attrs ``model`` (its name),
    ``model_params`` (JSON of its parameters) and ``model_label`` (its label, for figure titles).

    ``inputs`` maps each input label to the path of the store read under it; the attr ``inputs`` is
    its JSON text, label -> the store's file name (``json.loads`` reads it back).
    """
    if model is None:
        from walker.models import simplest

        model = simplest()
    return {
        "stage": stage,
        "model": model.name,
        "model_params": json.dumps(model.params, sort_keys=True),
        "model_label": model.label(),
        "gamma": float(gamma) if gamma is not None else "all",
        "config_yaml": config_yaml,
        "config_sha256": hashlib.sha256(config_yaml.encode()).hexdigest(),
        "cache_key": key,
        "code_version": code,
        "package_versions": json.dumps(versions(), sort_keys=True),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "schema_version": SCHEMA_VERSION,
        "inputs": json.dumps({n: os.path.basename(p) for n, p in (inputs or {}).items()}, sort_keys=True),
        "complete": False,
    }
