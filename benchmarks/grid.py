"""What grids cost through the pipeline: the main job, the cost of a tile beyond its kernel, a refined
4096^2 grid, and the steps stage against walker alone (peak memory, time versus n_max).

    python benchmarks/grid.py              # everything below, then the section in docs/benchmarks.md
    python benchmarks/grid.py --sizes 256 --n-max 50 100 200 400 --no-job --no-tiles --no-refined

*Main job*: ``python -m pipeline`` (every data stage at gamma = 0.011) on the default 512^2 grid and at
1024^2 (``'grid.shape=[1024,1024]' 'grid.chunk=[256,256]'``), each in a fresh output root with numba's
cache warm: wall time and the child's peak RSS. *Start-up*: importing walker and the CLI, ``--help``,
and the default job again once every store is made (its fixed cost). *Tile cost beyond its kernel*:
for every 128^2 tile of a 1024^2 steps store, the stage's tile (its kernel plus assembling the
dataset) less the kernel alone on the same points, plus writing the tile into the store; the
template and completion once per store. *Refined 4096^2*: the steps stage alone (``grid.refine=8``,
tiles of 512^2) in a child process: wall time and peak RSS.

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
At the end the table goes into ``docs/benchmarks.md`` (section ``grid``, with date, machine and
command; ``--no-write``: print only).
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
from _report import markdown_table, write_section  # noqa: E402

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


def measure(size, n_max, chunk, repeats=1, threads=0) -> list:
    """One table row (cells of :data:`HEADER`, then whether the pipeline's steps equal walker's):
    pipeline and walker-alone timings (best of ``repeats``, the two alternating so that load from
    elsewhere hits both alike), overhead, peak memory, basin fraction."""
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
    return [
        f"{size}^2",
        n_max,
        f"{wall_p:.2f}",
        f"{n / wall_p:.0f}",
        f"{wall_w:.2f}",
        f"{n / wall_w:.0f}",
        f"{wall_s / wall_w - 1:.1%}",
        f"{wall_p / wall_w - 1:.1%}",
        f"{peak:.0f}",
        f"{float((out[0] >= n_max).mean()):.3f}",
        "yes" if same else "NO (MISMATCH pipeline vs walker!)",
    ]


HEADER = ("size", "n_max", "pipeline s", "pts/s", "walker s", "pts/s", "ovh", "ovh+att", "peak MiB", "in B")
WIDTHS = (6, 5, 10, 10, 9, 10, 7, 7, 8, 6)


def fixed_width(cells) -> str:
    """One line of the printed table: the first len(WIDTHS) cells right-aligned, then a mismatch note."""
    line = " ".join(f"{c!s:>{w}}" for c, w in zip(cells, WIDTHS, strict=False))
    return line + ("" if len(cells) <= len(WIDTHS) or cells[len(WIDTHS)] == "yes" else "  " + cells[-1])


def child_run(args, root, cmd=None) -> tuple[float, float]:
    """``(wall seconds, peak RSS MiB)`` of ``python -m pipeline *args`` (or of ``cmd``) in a child
    process."""
    import subprocess
    import sys

    env = dict(os.environ, MPLBACKEND="Agg")
    if cmd is None:
        where = [f"output.root={root}/out", f"hydra.run.dir={root}/run"]
        cmd = [sys.executable, "-m", "pipeline", *args, *where]
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    child, peak = psutil.Process(proc.pid), 0
    while proc.poll() is None:
        try:
            peak = max(peak, sum(p.memory_info().rss for p in [child, *child.children(recursive=True)]))
        except psutil.Error:
            pass
        time.sleep(0.05)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed: {proc.stderr.read()[-2000:]}")
    return wall, peak / 2**20


def main_job_rows() -> list:
    """The main job (every data stage) at 512^2 and 1024^2: wall and peak memory."""
    rows = []
    for label, args in (
        ("512^2 (default)", []),
        ("1024^2", ["grid.shape=[1024,1024]", "grid.chunk=[256,256]"]),
    ):
        with tempfile.TemporaryDirectory() as root:
            wall, peak = child_run(args, root)
        rows.append([label, f"{wall:.1f}", f"{peak:.0f}"])
        print("main job", *rows[-1], flush=True)
    return rows


def startup_rows(repeats=3) -> list:
    """The fixed cost of a run, best of ``repeats``: importing walker and the CLI, ``--help``, and
    the default job with every store already made (compose, check, open and verify seven stores)."""
    import sys

    rows = []
    with tempfile.TemporaryDirectory() as root:
        child_run([], root)  # make the seven stores once
        for label, cmd in (
            ("import walker", [sys.executable, "-c", "import walker"]),
            ("import pipeline.cli", [sys.executable, "-c", "import pipeline.cli"]),
            ("python -m pipeline --help", [sys.executable, "-m", "pipeline", "--help"]),
            ("python -m pipeline, every store cached", None),
        ):
            wall = min(child_run([], root, cmd)[0] for _ in range(repeats))
            rows.append([label, f"{wall:.2f}"])
            print("start-up", *rows[-1], flush=True)
    return rows


def tile_rows(size=1024, chunk=128) -> list:
    """Per-tile cost beyond the kernel (median and 90th percentile over the tiles, ms), and the
    template and completion of the store (ms)."""
    import walker
    from pipeline import store
    from pipeline.config import compose_plain, grids
    from pipeline.stages import STAGES

    cfg = compose_plain(
        [f"grid.shape=[{size},{size}]", f"grid.chunk=[{chunk},{chunk}]", "steps.capture=false"], GAMMA
    )
    st = STAGES["steps"]
    ctx = st.prepare(cfg, {})
    tiling = st.template(cfg, ctx)
    over, write = [], []
    with tempfile.TemporaryDirectory() as root:
        path = os.path.join(root, "s.zarr")
        t0 = time.perf_counter()
        store.create_template(path, tiling.dataset, tiling.n_tiles)
        t_template = time.perf_counter() - t0
        for i in range(tiling.n_tiles[0]):
            for j in range(tiling.n_tiles[1]):
                w = tiling.window(i, j)
                th, dth = grids.points(cfg["grid"], w)
                t0 = time.perf_counter()
                walker.count_steps_serial(th, dth, GAMMA, cfg["steps"]["n_max"], settings=ctx.settings)
                t1 = time.perf_counter()
                ds = st.tile(cfg, ctx, w)
                t2 = time.perf_counter()
                store.write_tile(path, ds, w, (i, j))
                t3 = time.perf_counter()
                over.append((t2 - t1) - (t1 - t0) + (t3 - t2))
                write.append(t3 - t2)
        t0 = time.perf_counter()
        store.mark_complete(path, verify=False)
        t_complete = time.perf_counter() - t0
    ms = 1e3 * np.array(over)
    rows = [
        [
            f"{len(ms)} tiles of {chunk}^2",
            f"{np.median(ms):.1f}",
            f"{np.percentile(ms, 90):.1f}",
            f"{1e3 * np.median(write):.1f}",
        ],
    ]
    print("tile overhead ms (median, p90, write median):", *rows[0][1:], flush=True)
    return rows, 1e3 * t_template, 1e3 * t_complete


def refined_rows(size=4096) -> list:
    """The steps stage alone, refined, at ``size``^2 in tiles of 512^2: wall and peak memory."""
    args = [
        f"grid.shape=[{size},{size}]",
        "grid.chunk=[512,512]",
        "grid.refine=8",
        "stages=[steps]",
        "gamma=0.019",
    ]
    with tempfile.TemporaryDirectory() as root:
        wall, peak = child_run(args, root)
    print(f"refined {size}^2: {wall:.1f} s, {peak:.0f} MiB", flush=True)
    return [
        [
            f"{size}^2 refined (R = 8, 512^2 tiles, gamma = 0.019, steps and its attractor)",
            f"{wall:.1f}",
            f"{peak:.0f}",
        ]
    ]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="*", default=[256, 512, 1024, 2048])
    ap.add_argument(
        "--n-max", type=int, nargs="*", default=[50, 100], help="n_max values at the smallest size"
    )
    ap.add_argument("--chunk", type=int, default=256, help="tile size (at most size/4: >= 16 tiles)")
    ap.add_argument("--repeats", type=int, default=3, help="best of this many runs of each")
    ap.add_argument("--threads", type=int, default=0, help="dask threads (0: the pipeline's default)")
    ap.add_argument(
        "--no-write", dest="write", action="store_false", help="print only (no section in docs/benchmarks.md)"
    )
    ap.add_argument("--no-job", dest="job", action="store_false", help="skip the main job")
    ap.add_argument("--no-tiles", dest="tiles", action="store_false", help="skip the per-tile cost")
    ap.add_argument("--no-refined", dest="refined", action="store_false", help="skip the refined 4096^2 run")
    ap.add_argument("--refined-size", type=int, default=4096)
    args = ap.parse_args(argv)

    import walker

    walker.count_steps(np.array([0.2]), np.array([-0.2]), GAMMA, 5)  # compile / load numba's cache
    walker.count_steps_serial(np.array([0.2]), np.array([-0.2]), GAMMA, 5)
    with tempfile.TemporaryDirectory() as tmp:  # imports (dask.array, zarr, xarray) are not throughput
        pipeline_run(32, 5, 16, tmp)
    title = f"cores: {os.cpu_count()}, gamma={GAMMA}, rotated window, tiles <= {args.chunk}^2 (>= 16 tiles)"
    print(title)
    print(fixed_width(HEADER))
    runs = [(200, s) for s in args.sizes] + [
        (n, min(args.sizes)) for n in args.n_max if n != 200 and args.sizes
    ]
    parts = []
    if args.job:
        parts.append(
            "**Main job** (`python -m pipeline`, every data stage, gamma = 0.011; numba's cache warm):\n\n"
            + markdown_table(("grid", "wall s", "peak MiB"), main_job_rows())
        )
        parts.append(
            "**Start-up** (a child process each, best of 3; the last row is the default job's fixed cost):"
            "\n\n" + markdown_table(("command", "wall s"), startup_rows())
        )
    if args.tiles:
        trows, t_tmpl, t_done = tile_rows()
        parts.append(
            "**A tile's cost beyond its kernel** (the stage's tile less the kernel alone on its points, "
            "plus writing it; 1024^2 in 128^2 tiles, capture off), ms:\n\n"
            + markdown_table(("tiles", "median", "90th percentile", "write (median)"), trows)
            + f"\n\nPer store: template {t_tmpl:.0f} ms, completion {t_done:.0f} ms."
        )
    if args.refined:
        parts.append(
            "**Refined grid** (a child process: `stages=[steps]`, so the attractor store too):\n\n"
            + markdown_table(("run", "wall s", "peak MiB"), refined_rows(args.refined_size))
        )
    rows = []
    for n_max, size in runs:
        rows.append(measure(size, n_max, args.chunk, args.repeats, args.threads))
        print(fixed_width(rows[-1]), flush=True)
    if rows:
        parts.append(
            f"**The steps stage against walker alone** ({title}; best of {args.repeats}. *ovh*: the steps "
            "stage over walker alone; *ovh+att*: with the attractor stage it needs first; *same*: the "
            "stored steps equal walker's):\n\n" + markdown_table((*HEADER, "same"), rows)
        )
    if args.write:
        print("wrote", write_section("grid", "Grids through the pipeline", "\n\n".join(parts)))


if __name__ == "__main__":
    main()
