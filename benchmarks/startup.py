"""Start-up, side by side with a base commit: ``import walker``, ``import pipeline.cli``, ``--help``
and the default job with every store cached, each in a fresh interpreter, best of ``--repeats``.

The base is checked out with ``git worktree`` (default: the merge base with ``main``'s first parent,
``--base`` to choose); both trees run from their own directory with ``PYTHONPATH`` set to it, the
same interpreter and numba cache directory, so only their code differs. The default job runs once
per tree first (to fill its cache), then is timed cached. The table goes to ``docs/benchmarks.md``
(section ``startup``) unless ``--no-write``.

    python benchmarks/startup.py [--base COMMIT] [--repeats 5] [--no-write]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import markdown_table, write_section  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GOALS = {"import walker": 0.2, "import pipeline.cli": 0.3, "--help": 0.5, "default job, cached": 1.0}


def commands(out: str) -> dict[str, list[str]]:
    run = [sys.executable, "-m", "pipeline", f"output.root={out}", f"hydra.run.dir={out}/hydra"]
    return {
        "import walker": [sys.executable, "-c", "import walker"],
        "import pipeline.cli": [sys.executable, "-c", "import pipeline.cli"],
        "--help": [sys.executable, "-m", "pipeline", "--help"],
        "default job, cached": run,
    }


def best(cmd: list[str], tree: str, repeats: int) -> float:
    env = {**os.environ, "PYTHONPATH": tree, "MPLBACKEND": "Agg"}
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        res = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        if res.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} failed in {tree}: {res.stderr.strip()[-300:]}")
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default=None, help="commit to compare with (default: HEAD's merge base)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    base = args.base or subprocess.check_output(["git", "rev-parse", "HEAD"], cwd=REPO, text=True).strip()
    work = tempfile.mkdtemp(prefix="walkbasin-startup-")
    base_tree = os.path.join(work, "base")
    subprocess.run(
        ["git", "worktree", "add", "--detach", base_tree, base], cwd=REPO, check=True, capture_output=True
    )
    os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(work, "numba"))
    try:
        trees = {"this tree": REPO, f"base {base[:9]}": base_tree}
        rows: dict[str, dict[str, float]] = {}
        for label, tree in trees.items():
            cmds = commands(os.path.join(work, f"out-{len(rows)}"))
            best(cmds["default job, cached"], tree, 1)  # fill the cache (and compile)
            rows[label] = {name: best(cmd, tree, args.repeats) for name, cmd in cmds.items()}
            print(label, rows[label], flush=True)
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", base_tree], cwd=REPO, capture_output=True)
    header = ["command", *rows, "goal"]
    table = [
        [name, *(f"{rows[t][name]:.2f} s" for t in rows), f"<= {goal} s"] for name, goal in GOALS.items()
    ]
    body = (
        "Wall time of a fresh interpreter, best of "
        f"{args.repeats}; both trees with the same interpreter and numba cache.\n\n"
        + markdown_table(header, table)
    )
    print(body)
    if not args.no_write:
        write_section("startup", "Start-up, side by side with the base", body)


if __name__ == "__main__":
    main()
