"""The whole ``task=robustness`` per slope: wall time of the pipeline run, every store computed.

Usage: ``python benchmarks/robustness_task.py [--gammas 0.009 0.011 0.013 0.016] [--overrides ...]
[--no-write]``

Per slope, ``python -m pipeline task=robustness gamma=<g> <overrides>`` in a fresh output root (so
the steps, attractor, robustness and terrain stores are all computed; numba's kernels compiled
beforehand by a smoke run, so no compilation is timed), on the machine's cores (2 on CI). The
default is the task's default resolution (``grid=default``: the rotated window at 512^2,
``robustness`` and ``terrain`` at their defaults). Goal: under a minute per slope. Writes the table
to ``docs/benchmarks.md`` (section ``robustness_task``).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

from _report import markdown_table, write_section


def _run(args, root):
    t0 = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "pipeline", *args, f"output.root={root}"], capture_output=True, text=True
    )
    if res.returncode != 0:
        raise SystemExit(res.stderr[-2000:])
    return time.perf_counter() - t0, res.stdout


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--gammas", type=float, nargs="+", default=[0.009, 0.011, 0.013, 0.016])
    p.add_argument("--overrides", nargs="*", default=[], help="more overrides for every run")
    p.add_argument("--no-write", action="store_true")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as warm:
        _run(["task=robustness", "grid=smoke", "terrain=smoke", "robustness=smoke"], warm)
    rows = []
    for g in a.gammas:
        with tempfile.TemporaryDirectory() as root:
            sec, out = _run(["task=robustness", f"gamma={g}", *a.overrides], root)
        computed = sum(1 for ln in out.splitlines() if ln.startswith("  ") and " computed " in ln)
        rows.append((f"{g:g}", computed, f"{sec:.1f}"))
        print(f"gamma={g:g}: {sec:.1f} s, {computed} stores computed", flush=True)
    body = markdown_table(("gamma", "stores computed", "wall time (s)"), rows)
    body += (
        f"\n\nOne `task=robustness` run per slope from empty stores, kernels compiled, "
        f"{os.cpu_count()} cores; overrides: {' '.join(a.overrides) or 'none (the defaults)'}."
    )
    if not a.no_write:
        print("wrote", write_section("robustness_task", "The whole robustness task per slope", body))


if __name__ == "__main__":
    main()
