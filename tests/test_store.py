"""Stores: template then tiles, done marks, completion, atomic publish, locks, refusing incomplete stores."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import xarray as xr

from pipeline import store
from pipeline.results import IncompleteStore, open_path
from pipeline.stages.base import Tiling
from pipeline.store import checksums


def _template(n=8, c=4):
    import dask.array as da

    ds = xr.Dataset(
        {"a": (("y", "x"), da.zeros((n, n), dtype="int16", chunks=(c, c)), {"units": "1", "long_name": "a"})},
        coords={"x": ("x", np.arange(n, dtype=float)), "y": ("y", np.arange(n, dtype=float))},
    )
    ds.attrs.update(store.provenance("test", 0.01, "a: 1\n", "k" * 64, "code"))
    return Tiling(ds, ("y", "x"), (c, c))


def test_template_tiles_complete(tmp_path):
    path = str(tmp_path / "s.zarr")
    t = _template()
    store.create_template(path, t.dataset, t.n_tiles)
    assert store.status(path, "k" * 64) == "partial"
    assert not store.done_mask(path).any()
    with pytest.raises(store.StoreError):
        store.mark_complete(path)
    for i in range(2):
        for j in range(2):
            w = t.window(i, j)
            tile = xr.Dataset({"a": (("y", "x"), np.full((4, 4), 10 * i + j, dtype="int16"))})
            store.write_tile(path, tile, w, (i, j))
    assert store.done_mask(path).all()
    store.mark_complete(path)
    assert store.status(path, "k" * 64) == "complete"
    assert store.status(path, "j" * 64) == "mismatch"
    ds = open_path(path)
    assert ds["a"].values[5, 1] == 10 and ds["a"].attrs["units"] == "1"
    assert ds.attrs["complete"] is True and ds.attrs["config_sha256"]


def test_no_temp_dirs_left(tmp_path):
    path = str(tmp_path / "s.zarr")
    t = _template()
    store.create_template(path, t.dataset, t.n_tiles)
    store.publish(str(tmp_path / "w.zarr"), xr.Dataset({"b": ("s", np.arange(3.0))}))
    assert sorted(os.listdir(tmp_path)) == ["s.zarr", "w.zarr"]


def test_incomplete_store_is_refused(tmp_path):
    path = str(tmp_path / "s.zarr")
    t = _template()
    store.create_template(path, t.dataset, t.n_tiles)
    with pytest.raises(IncompleteStore, match="incomplete"):
        open_path(path)
    with pytest.raises(IncompleteStore, match="no store"):
        open_path(str(tmp_path / "nothing.zarr"))


def test_other_schema_version_is_not_reused(tmp_path):
    path = str(tmp_path / "s.zarr")
    t = _template()
    t.dataset.attrs["schema_version"] = -1
    store.create_template(path, t.dataset, t.n_tiles)
    assert store.status(path, "k" * 64) == "mismatch"


def test_torn_directory_is_not_trusted(tmp_path):
    path = tmp_path / "s.zarr"
    path.mkdir()
    (path / "junk").write_text("x")
    assert store.status(str(path), "k" * 64) == "mismatch"


def test_lock_serialises(tmp_path):
    path = str(tmp_path / "s.zarr")
    order = []

    def worker(name):
        with store.lock(path, poll=0.01):
            order.append(f"{name}+")
            time.sleep(0.05)
            order.append(f"{name}-")

    threads = [threading.Thread(target=worker, args=(n,)) for n in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert order[0][0] == order[1][0] and order[2][0] == order[3][0]
    assert not os.path.exists(path + ".lock")


def test_stale_lock_of_dead_process_is_broken(tmp_path):
    path = str(tmp_path / "s.zarr")
    proc = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead_pid = int(proc.stdout)
    import socket

    with open(path + ".lock", "w") as f:
        f.write(f"{socket.gethostname()} {dead_pid}")
    with store.lock(path, timeout=5, poll=0.01):
        pass


def test_live_lock_times_out(tmp_path):
    path = str(tmp_path / "s.zarr")
    with store.lock(path):
        with pytest.raises(store.StoreError, match="locked"):
            with store.lock(path, timeout=0.1, poll=0.01):
                pass


def test_store_path_names():
    assert store.store_path("out", "steps", "3f9a2c1e" + "0" * 56, 0.016) == os.path.join(
        "out", "store", "steps", "gamma=0.016-3f9a2c1e.zarr"
    )
    assert store.store_path("out", "sweep", "abcdef12" * 8, None).endswith("sweep/abcdef12.zarr")


_BIG = ["grid=default", "grid.shape=[640,512]", "grid.chunk=[128,256]", "steps.capture=false"]
_STAGE_TEMPLATES = (
    ("steps", _BIG),  # 2-D coordinates larger than one of zarr's own chunks
    ("steps", [*_BIG, "grid.refine=4", "grid.refine_audit=0.01"]),
    ("preimage", []),
    (None, None),  # the test template
)


def _stage_template(name, over):
    from pipeline.results import compose
    from pipeline.stages import STAGES

    if name is None:
        return _template()
    st, cfg = STAGES[name], compose(over, gamma=0.011)
    t = st.template(cfg, st.prepare(cfg, {}) if st.prepare else None)
    t.dataset.attrs.update(store.provenance(name, 0.011, "a: 1\n", "k" * 64, "code"))
    return t


def _native_bools(meta: dict) -> dict:
    """Zarr metadata with xarray's legacy bool encoding (before 2026.9: int8 values, attr
    ``dtype: bool``) written as the native bool it stands for: the store keeps one format whatever
    xarray is installed, and every xarray reads both as bool."""
    for key, attrs in meta.items():
        name = key[: -len("/.zattrs")]
        if key.endswith("/.zattrs") and attrs.get("dtype") == "bool":
            if meta[f"{name}/.zarray"]["dtype"] == "|i1":
                del attrs["dtype"]
                meta[f"{name}/.zarray"]["dtype"] = "|b1"
    return meta


@pytest.mark.parametrize("name, over", _STAGE_TEMPLATES)
def test_template_is_what_xarray_writes(tmp_path, name, over):
    """create_template writes the arrays itself (one pass on zarr's event loop, not xarray's array by
    array): the metadata of every array and the opened dataset are identical to xarray's
    ``to_zarr(compute=False)`` of the same dataset (bools as native bools, as xarray writes them
    since 2026.9), for the stages' templates and the test one; the coordinates' checksums are the
    sha256 of the values in the stored dtype."""
    import json

    t = _stage_template(name, over)
    ours, ref = str(tmp_path / "ours.zarr"), str(tmp_path / "ref.zarr")
    store.create_template(ours, t.dataset, t.n_tiles)
    ds = store.template_dataset(t.dataset, t.n_tiles)
    ds.to_zarr(ref, mode="w", compute=False, consolidated=True, zarr_format=2)

    def meta(p):
        with open(os.path.join(p, ".zmetadata")) as f:
            return json.load(f)["metadata"]

    a, b = meta(ours), _native_bools(meta(ref))
    sums = a[".zattrs"].pop("checksums")
    seal = {k: a[".zattrs"].pop(k) for k in ("metadata_checksums", "attrs_sha256")}  # pipeline.store.metadata
    arrays = sorted(n.rsplit("/", 1)[0] for n in a if n.endswith("/.zarray"))
    assert sorted(seal["metadata_checksums"]) == arrays
    assert a == b
    coords = [n for n in ds.variables if ds[n].chunks is None]
    assert coords and sorted(sums) == sorted(coords)
    for n in coords:
        stored = np.dtype(a[f"{n}/.zarray"]["dtype"])
        assert sums[n] == checksums.digest(np.asarray(ds[n].values).astype(stored)).hex()
    x, y = xr.open_zarr(ours), xr.open_zarr(ref)
    for k in ("checksums", "metadata_checksums", "attrs_sha256"):
        x.attrs.pop(k)
    assert x.identical(y)
    assert store.status(ours, "k" * 64) == "partial" and store.damage_outside_tiles(ours, marks=False) is None


def test_template_refuses_what_it_cannot_write_like_xarray(tmp_path):
    t = _template()
    ds = t.dataset.assign(s=("x", np.array(["a"] * 8, dtype=object)))
    with pytest.raises(ValueError, match="'s'"):
        store.create_template(str(tmp_path / "s.zarr"), ds, t.n_tiles)
    ds = t.dataset.copy()
    ds["a"].encoding["scale_factor"] = 0.5  # xarray would apply it: refused, not silently dropped
    with pytest.raises(ValueError, match="'a'"):
        store.create_template(str(tmp_path / "e.zarr"), ds, t.n_tiles)
    ds = t.dataset.assign(b=("x", np.arange(8)))  # a data variable with values: not a template
    with pytest.raises(ValueError, match="lazy"):
        store.create_template(str(tmp_path / "b.zarr"), ds, t.n_tiles)
    assert not os.listdir(tmp_path)  # nothing half-written left behind


def test_digest_is_the_sha256_of_dtype_shape_and_bytes():
    """Checksums stored by earlier versions stay valid: the digest hashes the array's buffer, the same
    bytes as ``tobytes()`` (non-contiguous views included), after its dtype and shape."""
    import hashlib

    rng = np.random.default_rng(0)
    for a in (rng.random((5, 7)), rng.random((6, 6))[:, ::2], np.arange(12, dtype="int8"), np.ones(4, bool)):
        want = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode() + np.ascontiguousarray(a).tobytes())
        assert checksums.digest(a) == want.digest()
