"""When numba cannot cache: the package directory read-only, $HOME unwritable, NUMBA_CACHE_DIR unset
(an installed package run by a service account, a container with a read-only home). --help,
--version and config errors load no numba; a run caches the kernels in a temporary directory with a
one-line notice, or, where that is not writable either, stops with one line and exit 2 before
anything is written.

Root may write anywhere, so "unwritable" is made so for root too: every ``__pycache__`` of a copy of
the packages is a plain file, and $HOME and the temporary directory lie under a plain file."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def locked(tmp_path):
    """(env, cwd) of a process that sees a copy of the packages where no ``__pycache__`` can be made,
    a $HOME where nothing can be made, and a writable temporary directory."""
    site = tmp_path / "site"
    for pkg in ("walker", "pipeline"):
        shutil.copytree(
            os.path.join(REPO, pkg), site / pkg, ignore=shutil.ignore_patterns("__pycache__"), symlinks=True
        )
    for dirpath, _dirs, files in os.walk(site):
        if "__init__.py" in files:
            open(os.path.join(dirpath, "__pycache__"), "w").close()
    (tmp_path / "plainfile").write_text("")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_CACHE_DIR", "XDG_CACHE_HOME"))}
    env.update(PYTHONPATH=str(site), HOME=str(tmp_path / "plainfile" / "home"), TMPDIR=str(tmp))
    return env, tmp_path


def _run(args, env, cwd, timeout=300):
    return subprocess.run(args, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def test_help_version_and_config_errors_load_no_numba(locked):
    env, cwd = locked
    probe = (
        "import sys, runpy; sys.argv = ['pipeline', *sys.argv[1:]];"
        "import pipeline.cli as c; rc = c.main();"
        f"assert c.__file__.startswith({str(cwd)!r}), c.__file__;"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('numba', 'scipy'));"
        "print('HEAVY', heavy); sys.exit(rc)"
    )
    for args, rc in ((["--help"], 0), (["--version"], 0), (["grid.shape=[0,0]"], 2)):
        res = _run([sys.executable, "-c", probe, *args], env, cwd)
        assert res.returncode == rc, res.stderr
        assert "Traceback" not in res.stderr + res.stdout
        assert "HEAVY []" in res.stdout, res.stdout[-300:]
        if rc == 2:
            assert len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_kernels_fall_back_to_a_temporary_cache_with_a_notice(locked):
    """Defining the kernels (numba's cache locator runs then) works and says where they go."""
    env, cwd = locked
    res = _run(
        [sys.executable, "-c", "import walker.stride, walker.lanes, walker.noise; print('ok')"], env, cwd
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "ok"
    notice = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(notice) == 1 and "NUMBA_CACHE_DIR" in notice[0], res.stderr
    assert os.path.isdir(os.path.join(env["TMPDIR"], f"walkbasin-numba-cache-{os.getuid()}"))


def test_a_run_without_any_writable_cache_stops_with_one_line(locked):
    """No temporary directory either (tempfile's, which would fall back to /tmp, is pointed below a
    plain file): one line naming NUMBA_CACHE_DIR, exit 2, no output root and no Hydra run dir."""
    env, cwd = locked
    out = cwd / "out"
    args = ["grid=smoke", "stages=[steps]", f"output.root={out}", f"hydra.run.dir={cwd}/h"]
    code = (
        f"import sys, tempfile; tempfile.tempdir = {str(cwd / 'plainfile' / 'tmp')!r}; "
        f"sys.argv = ['pipeline', *{args!r}]; from pipeline.cli import main; sys.exit(main())"
    )
    res = _run([sys.executable, "-c", code], env, cwd)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "NUMBA_CACHE_DIR" in lines[0], res.stderr
    assert not out.exists() and not (cwd / "h").exists()


@pytest.mark.slow
def test_a_run_computes_with_the_temporary_cache(locked):
    """The whole smoke run under those conditions (compiles every kernel afresh: slow)."""
    env, cwd = locked
    res = _run(
        [sys.executable, "-m", "pipeline", "grid=smoke", "stages=[steps]", f"output.root={cwd}/out"],
        env,
        cwd,
        timeout=900,
    )
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    assert "walkbasin-numba-cache" in res.stderr
