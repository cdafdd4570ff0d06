"""A stage's code version follows its import graph (pipeline.store.code): an edit of the code of any
walker or pipeline module a stage imports changes that stage's key, an edit of a docstring or a
comment changes no key, and a stage's key does not depend on modules it does not import."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest

from pipeline.config import compose_plain
from pipeline.engine.keys import stage_key
from pipeline.stages import STAGES
from pipeline.store import code

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def copy_roots(tmp_path, monkeypatch):
    """walker and pipeline copied under tmp_path; the code version reads the copies."""
    roots = {}
    for pkg in code.ROOT_PACKAGES:
        dst = tmp_path / pkg
        shutil.copytree(os.path.join(REPO, pkg), dst, ignore=shutil.ignore_patterns("__pycache__"))
        roots[pkg] = str(dst)
    original = code._root_dir
    monkeypatch.setattr(code, "_root_dir", lambda package: roots.get(package) or original(package))
    code.clear_caches()
    yield roots
    code.clear_caches()


def _versions() -> dict[str, str]:
    code.code_version.cache_clear()
    return {name: code.code_version(st.module) for name, st in STAGES.items()}


def _path(roots, module: str) -> str:
    top, *rest = module.split(".")
    base = os.path.join(roots[top], *rest)
    return base + ".py" if os.path.isfile(base + ".py") else os.path.join(base, "__init__.py")


def test_every_imported_module_enters_and_no_other(copy_roots):
    """Appending a statement to a module changes the version of exactly the stages whose import
    closure holds it: every module a stage imports, transitively, is tried."""
    base = _versions()
    closures = {name: set(code.closure(st.module)) for name, st in STAGES.items()}
    modules = sorted(set().union(*closures.values()))
    assert "pipeline.config.grids" in closures["steps"]  # window(): every grid point of the stage
    assert "walker.stride" in closures["steps"] and "walker.events" in closures["steps"]
    for module in modules:
        path = _path(copy_roots, module)
        text = open(path).read()
        with open(path, "a") as f:
            f.write("\n_edit_probe = 1\n")
        try:
            now = _versions()
        finally:
            open(path, "w").write(text)
        changed = {s for s in STAGES if now[s] != base[s]}
        assert changed == {s for s in STAGES if module in closures[s]}, module


def test_docstring_comment_and_layout_edits_change_nothing(copy_roots):
    base = _versions()
    path = _path(copy_roots, "pipeline.config.grids")
    text = open(path).read()
    edited = text.replace('"""', '"""Edited docstring. ', 1) + "\n# a comment\n\n\n"
    edited = edited.replace("def window(", "# why: a comment\ndef  window(", 1)
    assert edited != text
    open(path, "w").write(edited)
    assert _versions() == base


def test_names_resolve_to_their_defining_module(copy_roots):
    """``from walker import x``, ``import walker; walker.x`` and ``from walker.metrics import x`` reach
    the module defining x; the stages package's __init__ (which imports every stage) is not a parent
    dependency of one stage."""
    assert "walker.stride" in code.imported_modules("pipeline.stages.steps")
    assert "walker.separatrix" in code.closure("pipeline.stages.manifolds")
    assert "pipeline.stages" not in code.closure("pipeline.stages.attractor")
    assert "walker.refine" not in code.closure("pipeline.stages.attractor")


def test_editing_the_grid_window_recomputes_the_steps_store(tmp_path):
    """The hostile case: scale u in pipeline/config/grids.py's window() and the steps stage's key
    changes (the store would be computed, not served cached); the same for a key computed by a
    fresh interpreter reading the edited copy."""
    cfg = compose_plain(["grid=smoke"])
    before = stage_key("steps", cfg)
    pkg = tmp_path / "pipeline"
    shutil.copytree(os.path.join(REPO, "pipeline"), pkg, ignore=shutil.ignore_patterns("__pycache__"))
    grids = pkg / "config" / "grids.py"
    text = grids.read_text()
    script = (
        "from pipeline.engine.keys import stage_key; from pipeline.config import compose_plain;"
        f"import pipeline; assert pipeline.__file__.startswith({str(tmp_path)!r}), pipeline.__file__;"
        "print(stage_key('steps', compose_plain(['grid=smoke'])))"
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}

    def key() -> str:
        out = subprocess.run(
            [sys.executable, "-c", script], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120
        )
        assert out.returncode == 0, out.stderr
        return out.stdout.strip()

    assert key() == before
    grids.write_text(text.replace('"""', '"""A docstring edit. ', 1))
    assert key() == before
    scaled = text.replace('return tuple(grid["u"]),', 'return tuple(1.05 * u for u in grid["u"]),')
    assert scaled != text
    grids.write_text(scaled)
    assert key() != before
