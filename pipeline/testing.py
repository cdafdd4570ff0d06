"""Helpers for the pipeline's tests (like ``xarray.testing``): run the CLI, compare stores bit for bit
(same machine) or summarize them for a reference recorded on another (``store_summary``)."""

from __future__ import annotations

import contextlib
import math
import os
import socket
import subprocess
import sys

import numpy as np

__all__ = [
    "run_cli",
    "store_arrays",
    "array_digests",
    "assert_stores_identical",
    "statuses",
    "free_port",
    "local_cluster",
    "array_summary",
    "store_summary",
    "summary_values",
    "store_key",
    "SUMMARY_SAMPLES",
    "SUMMARY_QUANTILES",
]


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
    """``{stage: [status, ...]}`` from the CLI's store list (lines ``  <stage> <status> [grid] <path>``)."""
    out: dict = {}
    for line in stdout.splitlines():
        parts = line.split()
        if line.startswith("  ") and len(parts) >= 3 and parts[1] in ("computed", "resumed", "cached"):
            out.setdefault(parts[0], []).append(parts[1])
    return out


def store_arrays(path) -> dict:
    """Every array of a zarr store as numpy (the raw stored values, no decoding)."""
    import zarr

    g = zarr.open_group(str(path), mode="r", zarr_format=2)
    return {name: np.asarray(arr[...]) for name, arr in g.arrays()}


def array_digests(path, *, skip=("done", "tile_checksum")) -> dict:
    """``{array name: sha256 (first 32 hex digits) of its stored values}`` for every array of a store
    but the resume bookkeeping in ``skip``: what two stores must share to hold the same data."""
    from .store.checksums import digest

    return {name: digest(a).hex()[:32] for name, a in store_arrays(path).items() if name not in skip}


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


def free_port() -> int:
    """A TCP port on 127.0.0.1 that is free now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
    for p in reversed(procs):
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@contextlib.contextmanager
def local_cluster(
    workdir, *, n_workers=1, nthreads=2, nanny=True, env=None, memory_limit="2GiB", idle_timeout=300
):
    """A ``dask scheduler`` and ``n_workers`` ``dask worker`` processes bound to 127.0.0.1, with a
    bounded lifetime (scheduler idle timeout, worker death timeout), stopped (terminate, then kill)
    on exit. Workers run in ``/`` so that stores must be addressed absolutely; output goes to
    ``<workdir>/cluster.log``. Yields ``(address, workers)`` (the workers' ``Popen`` objects)."""
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    full = dict(os.environ if env is None else env)
    full.setdefault("MPLBACKEND", "Agg")
    log = open(os.path.join(str(workdir), "cluster.log"), "w")
    procs = []
    try:
        scheduler = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1"]
        scheduler += ["--port", str(port), "--no-dashboard", "--idle-timeout", str(idle_timeout)]
        procs.append(subprocess.Popen(scheduler, cwd=workdir, env=full, stdout=log, stderr=subprocess.STDOUT))
        worker = [sys.executable, "-m", "distributed.cli.dask_worker", address, "--host", "127.0.0.1"]
        worker += ["--nthreads", str(nthreads), "--no-dashboard", "--death-timeout", "60"]
        worker += ["--memory-limit", memory_limit] + ([] if nanny else ["--no-nanny"])
        workers = [
            subprocess.Popen(worker, cwd="/", env=full, stdout=log, stderr=subprocess.STDOUT)
            for _ in range(n_workers)
        ]
        procs += workers
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(n_workers, timeout=60)
        yield address, workers
    finally:
        _stop(procs)
        log.close()


# Cross-machine references (tests/data/reference.json): floats differ in their last bits where libm
# or the CPU differ, so a store is recorded as values to compare with a tolerance, not as digests.
SUMMARY_SAMPLES = 64
SUMMARY_QUANTILES = (0.0, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1.0)


def _packed(a: np.ndarray) -> str:
    import base64
    import zlib

    return base64.b64encode(zlib.compress(np.ascontiguousarray(a).tobytes(), 9)).decode("ascii")


def array_summary(a, *, samples=SUMMARY_SAMPLES) -> dict:
    """A JSON-able record of one array for comparison across machines: ``dtype``, ``shape`` and

    - integer and bool arrays: ``values``, every element (exact; :func:`summary_values` decodes it);
    - string arrays: ``values``, the list of its elements;
    - float arrays: ``nan``, the NaN mask (as ``values``); ``every`` and ``sample``, the flat elements
      ``0, every, 2 every, ...`` (at most ``samples`` of them, None for NaN; ``every`` is prime to
      the size); ``mean``, ``std`` and ``quantiles`` at :data:`SUMMARY_QUANTILES` of the finite
      elements (None when none is finite or when ``sample`` holds every element)."""
    a = np.asarray(a)
    out = {"dtype": a.dtype.str, "shape": list(a.shape)}
    if a.dtype.kind in "biu":
        out["values"] = _packed(a.astype(a.dtype.newbyteorder("<")))
    elif a.dtype.kind in "US":
        out["values"] = a.ravel().tolist()
    elif a.dtype.kind == "f":
        flat = a.ravel().astype(float)
        fin = flat[np.isfinite(flat)]
        # The smallest stride >= size / samples prime to the size: on a grid the sample then walks
        # through every column instead of repeating a few (a stride of 16 on 32 x 32 hits two).
        every = max(1, -(-flat.size // samples))
        while math.gcd(every, flat.size) > 1:
            every += 1
        out["nan"] = _packed(np.isnan(flat))
        out["every"] = every
        out["sample"] = [None if np.isnan(x) else float(x) for x in flat[::every]]
        stats = fin.size > 0 and every > 1  # a sample of every element says all the statistics do
        out["mean"] = float(fin.mean()) if stats else None
        out["std"] = float(fin.std()) if stats else None
        out["quantiles"] = np.quantile(fin, SUMMARY_QUANTILES).tolist() if stats else None
    else:
        raise ValueError(f"array dtype must be integer, bool, string or float, got {a.dtype}")
    return out


def summary_values(record: dict) -> np.ndarray:
    """The exact elements :func:`array_summary` packed: the integer or bool array itself, or a float
    record's NaN mask (flat)."""
    import base64
    import zlib

    raw = zlib.decompress(base64.b64decode(record["values" if "values" in record else "nan"]))
    if "values" not in record:
        return np.frombuffer(raw, dtype=bool)
    return np.frombuffer(raw, dtype=np.dtype(record["dtype"]).newbyteorder("<")).reshape(record["shape"])


def store_summary(path, *, skip=("done", "tile_checksum"), samples=SUMMARY_SAMPLES) -> dict:
    """``{array name: array_summary}`` for every array of a store but the resume bookkeeping in ``skip``."""
    return {
        name: array_summary(a, samples=samples) for name, a in store_arrays(path).items() if name not in skip
    }


def store_key(path) -> str:
    """``<stage>/gamma=<slope>`` of a store path ``.../store/<stage>/gamma=<slope>-<key>.zarr``."""
    stage, name = str(path).rstrip("/").split("/")[-2:]
    return f"{stage}/{name.split('-')[0]}"
