"""Throughput of a steps grid through the pipeline versus walker alone, peak memory, time versus n_max.

    python benchmarks/grid.py              # 256^2, 512^2, 1024^2 at n_max = 200; n_max 50, 100
    python benchmarks/grid.py --sizes 256 --n-max 50 100 200 400

gamma = 0.011 in the rotated window (u in [-0.04, 0.02], v in [0.2, 1]). For each size it prints the
wall time and points/s of the steps stage run by the pipeline (dask threads, cores + 1, tiles of
``--chunk``, zarr writes, cache into a temp dir) and of ``walker.count_steps`` alone (numba threads
over the same points), their ratio (the pipeline's overhead), and the peak RSS above the baseline
(sampled every 20 ms with psutil). Then the same at the smallest size for each ``--n-max``
(time versus n_max: the points of B dominate the cost, n_max strides each).
Each row is the best of ``--repeats`` runs of both (default 3), alternating. ``ovh``: the steps
stage's own time over walker alone; ``ovh+att``: with the attractor stage that the steps stage needs
first (the stable orbit for early capture; walker alone is handed that orbit). ``--threads``: dask
threads (default: the pipeline's, cores + 1).
Targets on 2 cores: 1024^2 <= 60 s, overhead <= 10 %, peak memory <= 1 GiB and flat in the grid size.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import threading
import time

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "walkbasin_numba"))

import numpy as np  # noqa: E402
import psutil  # noqa: E402

GAMMA = 0.011


class PeakRSS:
    """Context manager sampling this process's RSS; ``.peak_mib`` above the RSS at entry."""

    def __init__(self, dt=0.02):
        self.dt, self.proc = dt, psutil.Process()

    def __enter__(self):
        self.base = self.peak = self.proc.memory_info().rss
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()
        return self

    def _run(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, self.proc.memory_info().rss)
            time.sleep(self.dt)

    def __exit__(self, *exc):
        self._stop.set()
        self._t.join()

    @property
    def peak_mib(self):
        return (self.peak - self.base) / 2**20


def pipeline_run(size, n_max, chunk, root, threads=0):
    """Wall time of the steps stage through the pipeline (fresh store), and the store path."""
    from pipeline.engine import Executor, Runner
    from pipeline.results import compose

    # At least 16 tiles: the points of B cluster in the cusp of the V, so few big tiles balance badly.
    c = min(chunk, max(size // 4, 1))
    cfg = compose(
        [
            "grid=default",
            f"grid.shape=[{size},{size}]",
            f"grid.chunk=[{c},{c}]",
            f"steps.n_max={n_max}",
            f"steps.basin_check={min(50, n_max - 1)}",
            f"metrics.n_preimages={min(7, n_max - 1)}",
            f"output.root={root}",
        ],
        gamma=GAMMA,
    )
    ex = Executor("", threads, progress=False)
    t0 = time.perf_counter()
    res = Runner(ex).ensure("steps", cfg)
    wall = time.perf_counter() - t0
    ex.close()
    return wall, res.seconds, res.path, cfg


def walker_run(cfg):
    """Wall time of walker.count_steps alone (numba threads) on the same grid points, with the same
    early capture as the pipeline's store (the steps stage's own index, from the attractor store;
    none when steps.capture is off)."""
    import walker
    from pipeline.config import grids, integrator_settings
    from pipeline.engine import stage_path
    from pipeline.stages.steps import capture_for

    capture = capture_for(cfg, stage_path("attractor", cfg) if cfg["steps"]["capture"] else None)
    th, dth = grids.points(cfg["grid"])
    t0 = time.perf_counter()
    out = walker.count_steps(
        th,
        dth,
        GAMMA,
        cfg["steps"]["n_max"],
        settings=integrator_settings(cfg["integrator"]),
        capture=capture,
    )
    return time.perf_counter() - t0, out


def measure(size, n_max, chunk, repeats=1, threads=0) -> str:
    """One table row: pipeline and walker-alone timings (best of ``repeats``, the two alternating so
    that load from elsewhere hits both alike), overhead, peak memory, basin fraction."""
    import xarray as xr

    best = [np.inf, np.inf, np.inf]
    peak = 0.0
    for _ in range(repeats):
        root = tempfile.mkdtemp(prefix="walkbasin_bench_")
        try:
            with PeakRSS() as mem:
                wall_p, wall_s, path, cfg = pipeline_run(size, n_max, chunk, root, threads)
            wall_w, out = walker_run(cfg)
            same = np.array_equal(xr.open_zarr(path)["steps"].values, out[0])
        finally:
            shutil.rmtree(root, ignore_errors=True)
        best = [min(b, x) for b, x in zip(best, (wall_p, wall_s, wall_w), strict=True)]
        peak = max(peak, mem.peak_mib)
    wall_p, wall_s, wall_w = best
    n = size * size
    return (
        f"{size:>5}^2 {n_max:>5} {wall_p:>10.2f} {n / wall_p:>10.0f} "
        f"{wall_w:>9.2f} {n / wall_w:>10.0f} {wall_s / wall_w - 1:>7.1%} {wall_p / wall_w - 1:>7.1%} "
        f"{peak:>8.0f} {float((out[0] >= n_max).mean()):>6.3f}"
        + ("" if same else "  (MISMATCH pipeline vs walker!)")
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument(
        "--n-max", type=int, nargs="+", default=[50, 100], help="n_max values at the smallest size"
    )
    ap.add_argument("--chunk", type=int, default=256, help="tile size (at most size/4: >= 16 tiles)")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many runs of each")
    ap.add_argument("--threads", type=int, default=0, help="dask threads (0: the pipeline's default)")
    args = ap.parse_args(argv)

    import walker

    walker.count_steps(np.array([0.2]), np.array([-0.2]), GAMMA, 5)  # compile / load numba's cache
    walker.count_steps_serial(np.array([0.2]), np.array([-0.2]), GAMMA, 5)
    with tempfile.TemporaryDirectory() as tmp:  # imports (dask.array, zarr, xarray) are not throughput
        pipeline_run(32, 5, 16, tmp)
    print(f"cores: {os.cpu_count()}, gamma={GAMMA}, rotated window, tiles <= {args.chunk}^2 (>= 16 tiles)")
    print(
        f"{'size':>6} {'n_max':>5} {'pipeline s':>10} {'pts/s':>10} {'walker s':>9} {'pts/s':>10} "
        f"{'ovh':>7} {'ovh+att':>7} {'peak MiB':>8} {'in B':>6}"
    )
    runs = [(200, s) for s in args.sizes] + [(n, min(args.sizes)) for n in args.n_max if n != 200]
    for n_max, size in runs:
        print(measure(size, n_max, args.chunk, args.repeats, args.threads))


if __name__ == "__main__":
    main()
