"""Boundary refinement (``grid.refine``) against the full computation: disagreement rates and speedup.

    python benchmarks/refine.py                                   # 1024^2, 4 gammas; 2048^2 at 0.011
    python benchmarks/refine.py --sizes 512 --gammas 0.011 --refine 4 --margins 0 1 --big 0

For each gamma and size, the steps stage runs through the pipeline (dask threads, one per core,
tiles of ``--chunk``, zarr writes, the attractor store for early capture made beforehand and not
timed) into a temp dir: in full (``grid.refine=1``) and refined (``grid.refine=R``,
``grid.refine_margin=M`` for each of ``--margins``), all with the same ``steps.capture`` setting.
It prints the fraction of grid points whose ``steps``, ``fall`` or ``in_basin`` differ between
the two (target <= 0.1 %), the fraction the kernel ran on (``computed``), wall and CPU times (this
process, all threads: less sensitive to other load on the machine) with the speedups (target
>= 4x), and whether the end states of the computed points are bit-identical.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "walkbasin_numba"))

import numpy as np  # noqa: E402


def _cfg(size, chunk, gamma, root, refine, margin, capture):
    from pipeline.results import compose

    c = min(chunk, max(size // 4, 1))
    return compose(
        [
            "grid=default",
            f"grid.shape=[{size},{size}]",
            f"grid.chunk=[{c},{c}]",
            f"grid.refine={refine}",
            f"grid.refine_margin={margin}",
            f"steps.capture={str(capture).lower()}",
            f"output.root={root}",
        ],
        gamma=gamma,
    )


def run_steps(cfg):
    """(wall seconds of the steps stage alone, opened store); its inputs are made first, untimed."""
    import xarray as xr

    from pipeline.execute import Executor
    from pipeline.run import Runner
    from pipeline.stages import STAGES

    ex = Executor("", 0, progress=False)
    runner = Runner(ex)
    for _, (name, c) in STAGES["steps"].inputs(cfg).items():
        runner.ensure(name, c)
    t0, c0 = time.perf_counter(), time.process_time()
    res = runner.ensure("steps", cfg)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ex.close()
    return (wall, cpu), xr.open_zarr(res.path).load()


def measure(size, gamma, chunk, refine, margins, capture) -> list[str]:
    root = tempfile.mkdtemp(prefix="walkbasin_refine_")
    try:
        t_full, full = run_steps(_cfg(size, chunk, gamma, root, 1, 1, capture))
        rows = []
        for margin in margins:
            t_ref, ref = run_steps(_cfg(size, chunk, gamma, root, refine, margin, capture))
            rows.append(_row(size, gamma, margin, full, t_full, ref, t_ref))
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return rows


def _row(size, gamma, margin, full, t_full, ref, t_ref) -> str:
    differ = (
        (full["steps"].values != ref["steps"].values)
        | (full["fall"].values != ref["fall"].values)
        | (full["in_basin"].values != ref["in_basin"].values)
    )
    d_b = np.mean(full["in_basin"].values != ref["in_basin"].values)
    comp = ref["computed"].values
    same_end = np.array_equal(
        full["theta1_end"].values[comp], ref["theta1_end"].values[comp]
    ) and np.array_equal(full["dtheta1_end"].values[comp], ref["dtheta1_end"].values[comp])
    return (
        f"{size:>5}^2 {gamma:>7g} {margin:>6} {np.mean(differ):>9.3%} {d_b:>9.3%} {comp.mean():>9.2%} "
        f"{t_full[0]:>7.1f} {t_ref[0]:>7.1f} {t_full[0] / t_ref[0]:>6.2f}x "
        f"{t_full[1]:>7.1f} {t_ref[1]:>7.1f} {t_full[1] / t_ref[1]:>6.2f}x {'yes' if same_end else 'NO':>5} "
        f"{full['in_basin'].values.mean():>6.3f}"
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024])
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.011, 0.016, 0.0178, 0.019])
    ap.add_argument("--big", type=int, default=2048, help="extra size run at --big-gammas only (0 = none)")
    ap.add_argument("--big-gammas", type=float, nargs="+", default=[0.011])
    ap.add_argument("--chunk", type=int, default=256)
    ap.add_argument("--refine", type=int, default=4)
    ap.add_argument("--margins", type=int, nargs="+", default=[1], help="grid.refine_margin values")
    ap.add_argument("--no-capture", action="store_true", help="steps.capture=false in both runs")
    args = ap.parse_args(argv)

    import walker

    walker.count_steps_serial(np.array([0.2]), np.array([-0.2]), 0.011, 5)  # numba cache
    print(
        f"cores: {os.cpu_count()}, rotated window, refine={args.refine}, margins={args.margins}, "
        f"capture={'off' if args.no_capture else 'on'}, tiles <= {args.chunk}^2"
    )
    print(
        f"{'size':>6} {'gamma':>7} {'margin':>6} {'differ':>9} {'B differ':>9} {'computed':>9} "
        f"{'full s':>7} {'ref s':>7} {'wall x':>7} {'fullcpu':>7} {'refcpu':>7} {'cpu x':>7} "
        f"{'end=':>5} {'in B':>6}"
    )
    runs = [(s, g) for s in args.sizes for g in args.gammas]
    if args.big:
        runs += [(args.big, g) for g in args.big_gammas]
    for size, g in runs:
        for row in measure(size, g, args.chunk, args.refine, args.margins, not args.no_capture):
            print(row, flush=True)


if __name__ == "__main__":
    main()
