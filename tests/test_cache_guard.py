"""walker._cache_guard on a copy of walker's sources: stale compiled kernels are dropped, fresh ones
kept, the stamp rewritten, and an unusable cache directory never breaks the import.

numba's ``cache=True`` checks only the timestamp of the file that defines a kernel, so a kernel of
stride.py that calls a function of model.py would be served stale after model.py changed. Each check
imports walker's kernels (walker._jit runs the guard before the first is defined) in a fresh
subprocess on a copy of the package in a temporary directory, with
``NUMBA_CACHE_DIR`` pointing at a temporary cache, so the real sources and caches are never touched.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import shutil
import subprocess
import sys

import pytest

import walker

# A module added to the copy: a cached kernel that calls model.jump, the situation the guard is for
# (walker's own, stride_kernels.stride_one, costs ~10 s to compile; the slow test uses it).
PROBE_MODULE = """
from numba import njit

from .model import jump


@njit(cache=True)
def probe(theta1, dtheta1):
    return jump(theta1, dtheta1)
"""

PROBE = """
import json, walker
assert walker.__file__.startswith({pkg!r}), walker.__file__
out = {{}}
if {call} == "probe":
    from walker.probe_kernel import probe
    out["result"] = list(probe(-0.2, -0.2))
elif {call} == "stride":
    out["result"] = list(walker.stride(0.2, -0.2, 0.009))
else:  # the first kernel module imported: walker._jit runs the guard (import walker alone loads none)
    import walker.model
print(json.dumps(out))
"""

# model.py of the copy gets a new jump, used by stride.py's kernel (stride.py itself is unchanged):
# the rate after the jump doubled, which an up-to-date kernel must show.
NEW_JUMP = """

_jump_before = jump


@njit(cache=True, nogil=True)
def jump(theta1, dtheta1):
    a, b, c, d = _jump_before(theta1, dtheta1)
    return a, 2.0 * b, c, 2.0 * d
"""


# The same change for the stride kernel, which takes its jump from the models' equations.
NEW_IMPACT = """

_impact_before = impact


@njit(cache=True, nogil=True)
def impact(theta1, dtheta1, gamma, mp):
    a, b, c, d = _impact_before(theta1, dtheta1, gamma, mp)
    return a, 2.0 * b, c, 2.0 * d
"""


def _copy(tmp_path, name="walker_copy", *, guard=True):
    """walker copied to ``tmp_path/name/walker`` with the probe module added; ``guard=False``: the
    copy's guard not called before the kernels are defined (the control experiment)."""
    root = tmp_path / name
    src = os.path.dirname(walker.__file__)
    shutil.copytree(src, root / "walker", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    (root / "walker" / "probe_kernel.py").write_text(PROBE_MODULE)
    if not guard:
        jit = root / "walker" / "_jit.py"
        text = jit.read_text()
        assert text.count("\nprepare_kernel_cache()\n") == 1
        jit.write_text(text.replace("\nprepare_kernel_cache()\n", "\n"))
    return root, root / "walker"


def _run(root, pkg, cache, *, call):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHON"))}
    env.update(PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(cache))
    code = PROBE.format(pkg=str(pkg), call=repr(call))
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def _kernels(cache):
    """{file name: (inode, mtime_ns)} of every numba index and data file under ``cache``."""
    files = glob.glob(str(cache / "**" / "*.nbi"), recursive=True)
    files += glob.glob(str(cache / "**" / "*.nbc"), recursive=True)
    return {os.path.basename(p): (os.stat(p).st_ino, os.stat(p).st_mtime_ns) for p in files}


def _stamp(cache):
    """The guard's stamp under ``cache`` (None when there is none)."""
    paths = glob.glob(str(cache / "*" / "walker-sources.sha256"))
    assert len(paths) <= 1, paths
    if not paths:
        return None
    with open(paths[0]) as f:
        return f.read().strip()


def _expected_hash(pkg):
    """The stamp as walker._cache_guard.source_hash documents it, computed here: sha256 over the
    paths (relative to the package) and contents of the package's ``*.py`` files, sorted by path."""
    h = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(str(pkg), "**", "*.py"), recursive=True)):
        h.update(os.path.relpath(path, str(pkg)).encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()


def _stale_or_fresh(tmp_path, name, kernel, guard=True, edit=("model.py", NEW_JUMP)):
    """The scenario: build the cache by calling ``kernel``, call it again, change model.jump, import,
    call again (the control, ``guard=False``, skips the second call and the bare import). Returns
    the results and what the cache held at each point."""
    root, pkg = _copy(tmp_path, name, guard=guard)
    cache = tmp_path / f"{name}_cache"
    out = {"first": _run(root, pkg, cache, call=kernel)["result"], "kernels": _kernels(cache)}
    out["stamp"] = _stamp(cache)
    if guard:
        out["again"] = _run(root, pkg, cache, call=kernel)["result"]
        out["kernels_again"] = _kernels(cache)
    with open(pkg / edit[0], "a") as f:
        f.write(edit[1])
    if guard:
        _run(root, pkg, cache, call=None)
    out["kernels_after_change"] = _kernels(cache)
    out["stamp_after_change"] = _stamp(cache)
    out["new"] = _run(root, pkg, cache, call=kernel)["result"]
    out["pkg"] = pkg
    return out


def _check_guarded(out, old_hash, kernel_prefix, rate_index, jump_prefix="model.jump"):
    assert any(k.startswith(kernel_prefix) for k in out["kernels"]), sorted(out["kernels"])
    assert any(k.startswith(jump_prefix) for k in out["kernels"]), sorted(out["kernels"])
    assert out["stamp"] == old_hash
    assert out["again"] == out["first"]
    assert out["kernels_again"] == out["kernels"]  # a fresh cache: nothing dropped, nothing rewritten
    assert out["kernels_after_change"] == {}
    assert out["stamp_after_change"] == _expected_hash(out["pkg"]) != old_hash
    first, new = out["first"], out["new"]
    want = list(first)
    want[rate_index] = 2.0 * first[rate_index]
    assert new[: rate_index + 1] == want[: rate_index + 1], (first, new)


def test_stale_kernels_are_dropped_and_fresh_ones_kept(tmp_path):
    """On a copy of walker with a probe module (a cached kernel calling model.jump): (1) a first
    import and call write the kernels (probe's and jump's) and the stamp, which is the documented
    source hash; (2) a second import with unchanged sources keeps every cache file (same inode and
    mtime) and gives the same result; (3) after model.py changes (a new jump doubling the rate,
    probe_kernel.py untouched) a bare import drops every .nbi/.nbc file and rewrites the stamp to the
    new hash; (4) the probe then returns the new jump's result (the control,
    test_without_the_guard_numba_serves_the_stale_kernel, shows numba alone would not)."""
    out = _stale_or_fresh(tmp_path, "guarded", "probe")
    _, pkg = _copy(tmp_path, "hash_only")  # the unchanged sources' hash, computed on a fresh copy
    _check_guarded(out, _expected_hash(pkg), "probe_kernel.probe", 1)


def test_without_the_guard_numba_serves_the_stale_kernel(tmp_path):
    """The control of the test above: the same steps on a copy whose guard is not called at import
    give the old jump's result after model.py changed, numba's own check (the timestamp of the file
    defining the kernel, probe_kernel.py, unchanged) keeping the stale kernel. This is what makes the
    test above able to fail."""
    control = _stale_or_fresh(tmp_path, "unguarded", "probe", guard=False)
    assert control["new"] == control["first"], control  # stale: the old jump's result
    assert control["kernels_after_change"] and control["stamp"] is None  # nothing dropped, no stamp


@pytest.mark.slow
def test_stale_stride_kernel_is_dropped(tmp_path):
    """The same scenario with walker's own kernel: S (stride_kernels.stride_one, which inlines the
    models' impact) after the impact changed shows the new jump (the rate after the step doubled,
    exactly)."""
    out = _stale_or_fresh(tmp_path, "guarded", "stride", edit=("models/equations.py", NEW_IMPACT))
    _, pkg = _copy(tmp_path, "hash_only")
    _check_guarded(out, _expected_hash(pkg), "stride_kernels.stride_one", 1, "stride_kernels")


def test_a_comment_is_a_change(tmp_path):
    """Appending a comment to model.py (the case the issue names) changes the source hash, so the next
    import drops the cached kernels and rewrites the stamp: the guard does not tell harmless edits
    apart."""
    root, pkg = _copy(tmp_path)
    cache = tmp_path / "cache"
    _run(root, pkg, cache, call="probe")
    assert any(k.startswith("probe_kernel.probe") for k in _kernels(cache))
    before = _stamp(cache)
    with open(pkg / "model.py", "a") as f:
        f.write("\n# a comment\n")
    _run(root, pkg, cache, call=None)
    assert _kernels(cache) == {}
    assert _stamp(cache) == _expected_hash(pkg) != before


GUARD = """
import walker
from walker._cache_guard import invalidate_stale_kernels
assert walker.__file__.startswith({pkg!r})
print(invalidate_stale_kernels())
"""


def _unusable_cache(tmp_path, kind):
    if kind == "below a file":  # unusable for root too: a regular file where a directory must be
        (tmp_path / "afile").write_text("not a directory\n")
        return tmp_path / "afile" / "cache"
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    if os.access(ro, os.W_OK):
        ro.chmod(0o700)
        pytest.skip("running as a user who can write anywhere (the 'below a file' case covers it)")
    return ro / "cache"


@pytest.mark.parametrize("kind", ["below a file", "read-only directory"])
def test_unusable_cache_dir_does_not_break_the_import(tmp_path, kind):
    """With NUMBA_CACHE_DIR where nothing can be written (below a regular file: for every user; a
    read-only directory: for non-root users), ``import walker`` succeeds and the guard reports that
    it dropped nothing (False) instead of raising."""
    root, pkg = _copy(tmp_path)
    cache = _unusable_cache(tmp_path, kind)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHON"))}
    env.update(PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(cache))
    try:
        res = subprocess.run(
            [sys.executable, "-c", GUARD.format(pkg=str(pkg))],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
    finally:
        if kind != "below a file":
            (tmp_path / "ro").chmod(0o700)
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr[-3000:]
    assert res.stdout.strip().splitlines()[-1] == "False"
    assert not os.path.exists(cache)
