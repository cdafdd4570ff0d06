"""The documentation against the code: the generated configuration table, the README's size and
set-up commands, relative links, the pages of the site (every one in the nav), every figure and
every store documented, and the README's Python snippets (run as written, after the command the
README says to run first)."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys

import pytest

from pipeline.config import reference
from pipeline.testing import run_cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README = os.path.join(ROOT, "README.md")
DOCS = os.path.join(ROOT, "docs")
PAGES = sorted(os.path.join(DOCS, f) for f in os.listdir(DOCS) if f.endswith(".md"))
SETUP = ["pip install -e . && python -m pipeline", "pip install -e '.[test]' && python -m pytest"]
REGENERATE = "python -m pipeline.config.reference docs/configuration.md"


def read(path: str) -> str:
    with open(path, encoding="utf-8") as fh:
        return fh.read()


def code_blocks(text: str, lang: str) -> list[str]:
    """The fenced code blocks of ``text`` in language ``lang``."""
    return re.findall(rf"^```{lang}\n(.*?)^```", text, flags=re.S | re.M)


def without_code(text: str) -> str:
    """``text`` without fenced code blocks and inline code (where link syntax is only an example)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def test_configuration_table_is_generated_from_the_schema():
    page = read(os.path.join(DOCS, "configuration.md"))
    assert reference.BEGIN in page and reference.END in page, "docs/configuration.md lost its table markers"
    stored = page.partition(reference.BEGIN)[2].partition(reference.END)[0].lstrip("\n")
    assert stored == reference.table(), f"docs/configuration.md is stale: run `{REGENERATE}`"


def test_readme_is_short_and_starts_with_the_set_up_commands():
    text = read(README)
    lines, size = text.count("\n"), len(text.encode("utf-8"))
    assert lines <= 250, f"README.md has {lines} lines (at most 250: the rest belongs in docs/)"
    assert size <= 16 * 1024, f"README.md has {size} bytes (at most 16 KB: the rest belongs in docs/)"
    first = code_blocks(text, "bash")[0].splitlines()
    assert first == SETUP, "the README's first code block: the two set-up commands (.ci/run runs the second)"


@pytest.mark.parametrize("path", [README, *PAGES], ids=os.path.basename)
def test_relative_links_point_to_files_that_exist(path):
    missing = []
    for target in re.findall(r"!?\[[^\]]*\]\(([^)\s]+)", without_code(read(path))):
        if re.match(r"[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):  # a URL, or an anchor here
            continue
        file = target.split("#", 1)[0]
        if not os.path.exists(os.path.join(os.path.dirname(path), file)):
            missing.append(target)
    assert not missing, f"{os.path.relpath(path, ROOT)} links to files that do not exist: {missing}"


def test_the_site_lists_pages_that_exist_and_renders_modules_that_import():
    import yaml

    with open(os.path.join(ROOT, "mkdocs.yml")) as fh:
        site = yaml.safe_load(fh)
    assert site["docs_dir"] == "docs"
    listed = [next(iter(entry.values())) for entry in site["nav"]]
    assert [p for p in listed if not os.path.exists(os.path.join(DOCS, p))] == []
    for page in PAGES:
        for name in re.findall(r"^::: ([\w.]+)", read(page), flags=re.M):
            importlib.import_module(name)  # an API page naming a module that moved fails here


def test_every_page_is_in_the_nav():
    import yaml

    with open(os.path.join(ROOT, "mkdocs.yml")) as fh:
        listed = {next(iter(entry.values())) for entry in yaml.safe_load(fh)["nav"]}
    missing = sorted(os.path.basename(p) for p in PAGES if os.path.basename(p) not in listed)
    assert not missing, f"docs pages not in mkdocs.yml's nav: {missing}"


def test_every_figure_is_on_the_figures_page():
    """Each figure of pipeline.figures.FIGURES and of task=terrain is named on docs/figures.md (the
    terrain figures of one slope as ``terrain_map_gamma<g>``)."""
    from pipeline.figures import FIGURES, terrain_specs

    page = read(os.path.join(DOCS, "figures.md"))
    names = [spec.name for spec in FIGURES]
    names += [
        re.sub(r"gamma[0-9.]+$", "gamma<g>", spec.name) for spec in terrain_specs([0.011], [0.001], 0.001)
    ]
    missing = [n for n in names if f"`{n}`" not in page]
    assert not missing, f"docs/figures.md does not describe the figures {missing}"


def test_every_store_is_in_the_data_contract():
    from pipeline.stages import STAGES

    page = read(os.path.join(DOCS, "data.md"))
    missing = [name for name in STAGES if not re.search(rf"^## {re.escape(name)} \(", page, flags=re.M)]
    assert not missing, f"docs/data.md has no section for the stores of {missing}"


@pytest.mark.parametrize("path", [README, *PAGES], ids=os.path.basename)
def test_python_snippets_are_valid_python(path):
    for i, block in enumerate(code_blocks(read(path), "python")):
        compile(block, f"{os.path.basename(path)}, python block {i + 1}", "exec")


def test_readme_snippets_run_as_written(tmp_path):
    """After ``python -m pipeline grid=smoke`` (here only the stores the snippets read), in the same
    directory, every Python snippet of the README runs unchanged."""
    blocks = code_blocks(read(README), "python")
    assert blocks, "the README shows how to reopen a result in Python"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([ROOT, os.environ.get("PYTHONPATH", "")]))
    res = run_cli(["grid=smoke", "stages=[steps]"], tmp_path, env=env)
    assert res.returncode == 0, res.stderr
    for i, block in enumerate(blocks):
        out = subprocess.run(
            [sys.executable, "-c", block], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
        )
        assert out.returncode == 0, f"README python block {i + 1} failed:\n{out.stderr}"
