"""Record tests/data/reference.json, the stores tests/test_redesign_reference.py compares with: the runs
in RUNS through the CLI, each store summarized by pipeline.testing.store_summary (integer and bool
arrays whole, float arrays as a sparse sample and statistics), plus the attractor's invariants.

    python tests/data/make_reference.py [--outputs DIR] [--out tests/data/reference.json]

``--outputs`` keeps the CLI's output root (a second call with the same code finds every store cached).
Rerun this after a change that moves the numbers on purpose, and say so in the commit.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import platform
import subprocess
import sys
import tempfile

import numba
import numpy

import pipeline
from pipeline.testing import run_cli, store_key, store_summary

HERE = os.path.dirname(os.path.abspath(__file__))
# The runs main's digests were recorded with (main 51e6651, before the structure redesign), and a
# chaotic attractor, whose samples no two machines share: the test compares its invariants.
RUNS = {
    "smoke": ["grid=smoke", "gamma=0.011,0.016", "--multirun"],
    "refined128": [
        "grid=smoke",
        "grid.shape=[128,128]",
        "grid.chunk=[64,64]",
        "grid.refine=8",
        "stages=[steps]",
    ],
    "chaotic": ["gamma=0.019", "stages=[attractor]"],
}
# Attributes recorded beside the arrays: the attractor's invariants.
ATTRS = {"attractor": ("period", "lyapunov", "fell")}


def run_stores(run, outputs) -> dict:
    """Run ``RUNS[run]`` with its output root under ``outputs``: ``{store key: store path}``."""
    root = os.path.join(outputs, run)
    args = [*RUNS[run], f"output.root={root}", f"hydra.run.dir={root}/h", f"hydra.sweep.dir={root}/m"]
    res = run_cli(args, outputs)
    if res.returncode != 0:
        raise RuntimeError(f"{run}: {res.stderr}")
    return {store_key(p): p for p in sorted(glob.glob(os.path.join(root, "store", "*", "*.zarr")))}


def summary(path) -> dict:
    """``{"arrays": store_summary, "attrs": the recorded attributes}`` of one store."""
    import zarr

    attrs = dict(zarr.open_group(path, mode="r", zarr_format=2).attrs)
    keep = ATTRS.get(store_key(path).split("/")[0], ())
    return {"arrays": store_summary(path), "attrs": {k: attrs[k] for k in keep}}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--outputs", help="output root to keep (default: a temporary directory)")
    ap.add_argument("--out", default=os.path.join(HERE, "reference.json"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        outputs = os.path.abspath(args.outputs or tmp)
        os.makedirs(outputs, exist_ok=True)
        stores = {run: {k: summary(p) for k, p in run_stores(run, outputs).items()} for run in RUNS}
    # The commit of the code the CLI ran (the package imported here: PYTHONPATH may point elsewhere).
    code = os.path.dirname(os.path.dirname(os.path.abspath(pipeline.__file__)))
    commit = subprocess.run(
        ["git", "describe", "--always", "--dirty"], capture_output=True, text=True, cwd=code
    )
    ref = {
        "recorded_from": {
            "commit": commit.stdout.strip() or "unknown",
            "machine": f"{_cpu()} ({platform.machine()}), Python {platform.python_version()}, "
            f"numpy {numpy.__version__}, numba {numba.__version__}",
            "command": "python tests/data/make_reference.py",
        },
        "runs": RUNS,
        "stores": stores,
    }
    with open(args.out, "w") as fh:
        fh.write(_dumps(ref) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)


def _dumps(ref) -> str:
    """``ref`` as indented JSON but each array's record on one line: small, and diffs name the array."""
    lines = {}

    def compact(rec):
        lines[f"@{len(lines)}@"] = json.dumps(rec, sort_keys=True)
        return f"@{len(lines) - 1}@"

    for run in ref["stores"].values():
        for store in run.values():
            store["arrays"] = {k: compact(v) for k, v in store["arrays"].items()}
    text = json.dumps(ref, indent=1, sort_keys=True)
    for mark, line in lines.items():
        text = text.replace(f'"{mark}"', line, 1)
    return text


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            return next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or "unknown CPU"


if __name__ == "__main__":
    main()
