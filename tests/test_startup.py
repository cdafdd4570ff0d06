"""A start that costs nothing: importing the CLI, the config layer and walker loads no numba and no
scipy (a check of sys.modules in a fresh interpreter, not a timing), and walker's lazily loaded
names are all there (help, tab completion, ``from walker import x``)."""

from __future__ import annotations

import subprocess
import sys

import pytest

HEAVY = ("numba", "scipy", "matplotlib", "llvmlite")


def _heavy_after(statement: str) -> list[str]:
    code = (
        f"import sys; {statement}; print(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r})))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return eval(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "statement",
    [
        "import walker",
        "import walker.paper, walker.grid, walker.frames, walker.limits",
        "import pipeline.config",
        "import pipeline.cli",
        "import pipeline.stages, pipeline.engine, pipeline.tasks",
        "from pipeline.cli import check; check(['grid=smoke'])",
        "from pipeline.cli import help_page; help_page()",
    ],
)
def test_no_heavy_module_at_start(statement):
    assert _heavy_after(statement) == []


def test_every_public_name_of_walker_resolves():
    import walker

    for name in walker.__all__:
        assert getattr(walker, name) is not None, name
    assert set(walker.__all__) <= set(dir(walker))
    import walker.stride as _module  # noqa: F401 - binds the submodule on the package
    from walker import count_steps, stride  # noqa: F401 - from-import through __getattr__

    assert callable(walker.stride) and walker.stride.__name__ == "stride"
    assert walker.attractor.__name__ == "attractor"
    with pytest.raises(AttributeError, match="no attribute 'nonesuch'"):
        walker.nonesuch  # noqa: B018
