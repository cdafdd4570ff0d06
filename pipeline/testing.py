"""Helpers for the pipeline's tests (like ``xarray.testing``): run the CLI, compare stores bit for bit."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

__all__ = ["run_cli", "store_arrays", "assert_stores_identical", "statuses"]


def run_cli(args, cwd, *, env=None, timeout=300) -> subprocess.CompletedProcess:
    """``python -m pipeline *args`` in ``cwd`` (text output captured), with extra ``env`` variables."""
    full = dict(os.environ)
    full.setdefault("NUMBA_CACHE_DIR", os.path.join(str(cwd), ".numba_cache"))
    full["MPLBACKEND"] = "Agg"
    full.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "pipeline", *args],
        cwd=cwd,
        env=full,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def statuses(stdout: str) -> dict:
    """``{stage: [status, ...]}`` from the CLI's result listing (lines ``  <stage> <status> <path>``)."""
    out: dict = {}
    for line in stdout.splitlines():
        parts = line.split()
        if line.startswith("  ") and len(parts) == 3 and parts[1] in ("computed", "resumed", "cached"):
            out.setdefault(parts[0], []).append(parts[1])
    return out


def store_arrays(path) -> dict:
    """Every array of a zarr store as numpy (the raw stored values, no decoding)."""
    import zarr

    g = zarr.open_group(str(path), mode="r", zarr_format=2)
    return {name: np.asarray(arr[...]) for name, arr in g.arrays()}


def assert_stores_identical(a, b, *, ignore_attrs=("created", "package_versions")) -> None:
    """Same arrays (bit for bit, NaN == NaN), same dtypes, same attrs except ``ignore_attrs``."""
    import zarr

    xa, xb = store_arrays(a), store_arrays(b)
    assert sorted(xa) == sorted(xb), (sorted(xa), sorted(xb))
    for name in xa:
        assert xa[name].dtype == xb[name].dtype, name
        assert xa[name].tobytes() == xb[name].tobytes(), f"array {name} differs"
    ga = dict(zarr.open_group(str(a), mode="r", zarr_format=2).attrs)
    gb = dict(zarr.open_group(str(b), mode="r", zarr_format=2).attrs)
    for k in ignore_attrs:
        ga.pop(k, None)
        gb.pop(k, None)
    diff = {k: (ga.get(k), gb.get(k)) for k in set(ga) | set(gb) if ga.get(k) != gb.get(k)}
    assert not diff, diff
