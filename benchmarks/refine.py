"""Boundary refinement (``grid.refine``) against the full computation: disagreement rates and speedup.

    python benchmarks/refine.py   # 1024^2 (256^2 tiles), 4 gammas; 2048^2 (512^2 tiles): 0.011, 0.019
    python benchmarks/refine.py --sizes 512 --gammas 0.011 --refine 16 --margins 0 --big 0 --no-bound
    python benchmarks/refine.py --refine 8 16 --margins 0 --big 0 --no-bound --repeats 5
    python benchmarks/refine.py --gammas 0.019 --big 0 --margins 0 --audit 0.01 --no-bound

For each gamma and size, the steps stage runs through the pipeline (dask threads, cores + 1,
tiles of ``--chunk``, zarr writes, the attractor store for early capture made beforehand and not
timed) into a temp dir: in full (``grid.refine=1``) and refined (``grid.refine=R``,
``grid.refine_margin=M`` for each R of ``--refine`` and each M of ``--margins``; column ``R/M``), all
in the same rounds and with the same ``steps.capture`` setting.
It prints the fraction of grid points whose ``steps``, ``fall`` or ``in_basin`` differ between
the two (target <= 0.1 %), the fraction the kernel ran on (``computed``), wall and CPU times (this
process, all threads: less sensitive to other load on the machine) with the speedups (target
>= 4x), and whether the end states of the computed points are bit-identical; where points differ, a line
under the row says how many 8-connected features they form, the largest, and how many touch a
tile border. With ``--repeats`` of 2 or more, a line gives the wall speedup of each round on its own
(median and range): the best-of figures pair a full run and a refined run of different rounds, and
on a machine whose speed drifts by 15 % within minutes (seen here) the two can disagree.

``kernel`` and ``bound`` (unless ``--no-bound``): the kernel alone (``walker.count_steps``, all
cores, same capture) on every grid point, over the kernel on just the points the
refined run computed (``kernel``: refinement's own work, without the pipeline's fixed costs per run
and tile -- template, tile writes, scheduling) and on just the points with an 8-neighbour of another
label in the full grid (``bound``: what no refinement that computes both sides of every boundary can
beat; no lattice, no pipeline, no halo); best of ``--repeats`` (at least two) interleaved rounds.

``--breakdown``: a line under each refined row with the kernel's seconds (same timing) on every point,
the edge set, the points the run computed, and those of them outside the edge set split into the
coarse lattice, the tile borders and the rest: where refinement's excess over the bound goes.

``--fixed-cost``: a line under each refined row with the wall seconds of the same runs (full and
refined, same tiles, same store writes, best of as many separate rounds) with the walker replaced by
a lookup of its results (the full run's, and on a band around the grid where halos reach past it):
the pipeline's own cost per run -- template, cost pass, refinement's Python, tile writes,
completion -- which no faster kernel or smarter refinement reduces; as a fraction of the real
refined run; and whether the lookup run computed exactly the points the real one did (it must: the
labels are the same, so refinement takes the same decisions). A second line gives the same runs
with the walker but with tile writes and completion skipped (the store keeps only its template):
the speedup if storing tiles cost nothing, an upper bound for any faster store. With the bound
(the default), a third line: the kernel's seconds on every point over those on the edge set,
each plus the lookup run of the full grid (a pipeline that refines nothing: its template, tile
writes and completion): about the best wall speedup any refinement that computes both sides of
every boundary could reach through this pipeline on this machine (an estimate, not a proof: it
assumes the edge set spreads evenly over the cores, and full tiles, whose end states are all real,
cost a little more to compress than refined ones).

``--audit P``: each refined case runs again with ``grid.refine_audit=P``; a line under its row
compares the audit's estimate of the disagreement (``walker.refine.audit_summary``, with its 95 %
upper bound) with the disagreement measured in the run without the audit, and gives the audited
run's own disagreement (lower: the audit corrects what it finds) and speedup.

At the end the table, with the lines under its rows as a list, goes into ``docs/benchmarks.md``
(section ``refine``, with date, machine and command; ``--no-write``: print only).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time

os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "walkbasin_numba"))

import numpy as np  # noqa: E402
from _report import markdown_table, write_section  # noqa: E402


def _tile_side(size, chunk) -> int:
    """The tile side both runs use: ``chunk``, capped at size/4 so that a grid has at least 16 tiles."""
    return min(chunk, max(size // 4, 1))


def _cfg(size, chunk, gamma, root, refine, margin, capture, audit=0.0):
    from pipeline.results import compose

    c = _tile_side(size, chunk)
    return compose(
        [
            "grid=default",
            f"grid.shape=[{size},{size}]",
            f"grid.chunk=[{c},{c}]",
            f"grid.refine={refine}",
            f"grid.refine_margin={margin}",
            f"grid.refine_audit={audit}",
            f"steps.capture={str(capture).lower()}",
            f"output.root={root}",
        ],
        gamma=gamma,
    )


def run_steps(cfg):
    """(wall seconds, CPU seconds) of one fresh run of the steps stage alone, and its store's path;
    its inputs are made first, untimed."""
    from pipeline.engine import Executor, Runner, stage_path
    from pipeline.stages import STAGES

    ex = Executor("", 0, progress=False)
    runner = Runner(ex)
    for _, (name, c) in STAGES["steps"].inputs(cfg).items():
        runner.ensure(name, c)
    shutil.rmtree(stage_path("steps", cfg), ignore_errors=True)
    t0, c0 = time.perf_counter(), time.process_time()
    res = runner.ensure("steps", cfg)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    ex.close()
    return (wall, cpu), res.path


def round_times(cfgs: dict, repeats: int, walls: dict | None = None) -> tuple[dict, dict]:
    """Best wall and best CPU seconds of each config over ``repeats`` rounds, and each one's store
    path. Every round runs every config once, in turn, so a slow spell of this shared machine
    lands on all of them alike instead of on one config's block of repeats. ``walls``, if given,
    gets each config's wall seconds of every round, in order."""
    best = {k: (float("inf"), float("inf")) for k in cfgs}
    paths = {}
    for _ in range(repeats):
        for k, cfg in cfgs.items():
            t, paths[k] = run_steps(cfg)
            best[k] = (min(best[k][0], t[0]), min(best[k][1], t[1]))
            if walls is not None:
                walls.setdefault(k, []).append(t[0])
    return best, paths


def best_times(cfgs: dict, repeats: int, walls: dict | None = None) -> tuple[dict, dict]:
    """:func:`round_times`, with each config's store opened (and loaded) instead of its path."""
    import xarray as xr

    best, paths = round_times(cfgs, repeats, walls)
    return best, {k: xr.open_zarr(p).load() for k, p in paths.items()}


def paired_row(full_walls, ref_walls) -> str:
    """The wall speedup of each round (the full run over the refined run of the same round, run
    minutes apart rather than hours): median and range -- how far the best-of figure can be
    trusted on a machine whose speed drifts."""
    x = np.asarray(full_walls) / np.asarray(ref_walls)
    return (
        f"        wall x round by round ({x.size} rounds): median {np.median(x):.2f}x, "
        f"range {x.min():.2f}x-{x.max():.2f}x"
    )


def measure(
    size, gamma, chunk, refines, margins, capture, bound, repeats, audit=0.0, breakdown=False, fixed=False
) -> list:
    """The rows of one size and gamma: the full run against every refined case ``(R, M)`` of
    ``refines`` x ``margins``, all run in the same rounds. A row is a list of the cells of
    :data:`HEADER`, or a string: a note on the row above it."""
    root = tempfile.mkdtemp(prefix="walkbasin_refine_")
    cases = [(r, m) for r in refines for m in margins]
    try:
        cfgs = {"full": _cfg(size, chunk, gamma, root, 1, 1, capture)}
        for r, m in cases:
            cfgs[(r, m)] = _cfg(size, chunk, gamma, root, r, m, capture)
            if audit:
                cfgs[("audit", r, m)] = _cfg(size, chunk, gamma, root, r, m, capture, audit)
        walls: dict = {}
        t, ds = best_times(cfgs, repeats, walls)
        full = ds["full"]
        masks = {c: ds[c]["computed"].values for c in cases}
        parts = {c: (c[0], cfgs[c]["grid"]["chunk"]) for c in cases} if breakdown else None
        kt = kernel_times(cfgs["full"], full, masks, max(repeats, 2), parts) if bound or breakdown else {}
        plain = {k: c for k, c in cfgs.items() if k == "full" or k in cases}
        pad = max(refines) * (max(margins) + 2)
        fc, fc_computed = fixed_cost(plain, full, repeats, pad) if fixed else ({}, {})
        unwritten = write_free_times(plain, repeats) if fixed else {}
        rows = []
        for c in cases:
            ks = (kt["every"][0] / kt["edge"][0], kt["every"][0] / kt[c][0]) if bound else (np.nan,) * 2
            rows.append(_row(size, gamma, f"{c[0]}/{c[1]}", full, t["full"], ds[c], t[c], *ks))
            rows += _wrong_features(full, ds[c], cfgs[c]["grid"]["chunk"])
            if repeats > 1:
                rows.append(paired_row(walls["full"], walls[c]))
            if breakdown:
                rows.append(_breakdown_row(kt, c))
            if fixed:
                rows.append(
                    f"        without the walker (a lookup of the full run's results): full "
                    f"{fc['full']:.2f} s, refined {fc[c]:.2f} s ({fc[c] / t[c][0]:.0%} of the real "
                    f"refined run's {t[c][0]:.2f} s); same points computed: "
                    f"{'yes' if np.array_equal(fc_computed[c], masks[c]) else 'NO'}"
                )
                rows.append(
                    f"        with the walker but no tile writes and no completion (not a usable run): "
                    f"full {unwritten['full']:.2f} s, refined {unwritten[c]:.2f} s, "
                    f"{unwritten['full'] / unwritten[c]:.2f}x"
                )
                if bound:
                    # A full run modelled as the kernel on every point plus the pipeline of a run that
                    # refines nothing, over the kernel on the edge set alone (both sides of every
                    # boundary: what any exact refinement computes) plus the same pipeline. Kernel
                    # seconds from the same interleaved rounds, not against the full run's wall:
                    # this machine's speed drifts between the phases of the benchmark.
                    every, edge, pipe = kt["every"][0], kt["edge"][0], fc["full"]
                    rows.append(
                        f"        ceiling: (kernel on every point {every:.2f} s + unrefined pipeline "
                        f"{pipe:.2f} s) / (edge-set kernel {edge:.2f} s + {pipe:.2f} s) = "
                        f"{(every + pipe) / (edge + pipe):.2f}x, about the best any exact refinement "
                        "could do here"
                    )
            if audit:
                a = ("audit", *c)
                rows.append(_audit_row(audit, full, ds[c], t["full"], ds[a], t[a]))
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return rows


def lookup_kernel(cfg, full, pad: int):
    """A stand-in for ``pipeline.stages.steps._kernel`` that looks up the walker's results at grid
    indices -- ``full``'s (an opened full steps store of ``cfg``) inside the grid, and the walker's
    own, computed here, on a band of ``pad`` points around it (where a tile's halo reaches past the
    grid's edge) -- and stand-ins for ``pipeline.config.grids.points_at``/``points`` that hand the kernel
    grid indices (as floats) instead of coordinates: the steps stage with no walker in it, for
    :func:`fixed_cost`."""
    import walker
    from pipeline.config import grids, integrator_settings
    from pipeline.stages.steps import capture_for

    names = ("steps", "theta1_end", "dtheta1_end", "fall")
    ny, nx = full["steps"].shape
    rows, cols = np.meshgrid(np.arange(-pad, ny + pad), np.arange(-pad, nx + pad), indexing="ij")
    band = (rows < 0) | (rows >= ny) | (cols < 0) | (cols >= nx)
    th, dth = grids.points_at(cfg["grid"], rows[band], cols[band])
    outside = walker.count_steps(
        th,
        dth,
        cfg["gamma"],
        cfg["steps"]["n_max"],
        settings=integrator_settings(cfg["integrator"]),
        capture=capture_for(cfg, _attractor_path(cfg)),
    )
    tables = []
    for name, values in zip(names, outside, strict=True):
        t = np.empty(rows.shape, dtype=full[name].dtype)
        t[pad : pad + ny, pad : pad + nx] = full[name].values
        t[band] = values
        tables.append(t)
    last = (rows.shape[0] - 1, rows.shape[1] - 1)

    def kernel(cfg, inputs):
        def look(rows, cols):
            j = np.clip(np.asarray(rows).astype(np.intp) + pad, 0, last[0])
            i = np.clip(np.asarray(cols).astype(np.intp) + pad, 0, last[1])
            return tuple(t[j, i] for t in tables)

        return look

    def points_at(grid, rows, cols):
        rows, cols = np.broadcast_arrays(np.asarray(rows, float), np.asarray(cols, float))
        return rows, cols

    def points(grid, window=None):
        rows, cols = np.arange(float(ny)), np.arange(float(nx))
        if window is not None:  # as grids.points: the window's axes, then their meshgrid
            rows, cols = rows[window["y"]], cols[window["x"]]
        return tuple(np.meshgrid(rows, cols, indexing="ij"))

    return kernel, points_at, points


def fixed_cost(cfgs: dict, full, repeats: int, pad: int) -> tuple[dict, dict]:
    """Best wall seconds of each config's steps run (as :func:`best_times`) with the walker replaced
    by :func:`lookup_kernel` of ``full`` (the pipeline's cost without the kernel's), and each run's
    ``computed`` grid (to check that refinement computed the same points as with the walker)."""
    from unittest import mock

    from pipeline.config import grids
    from pipeline.stages import steps

    kernel, points_at, points = lookup_kernel(cfgs["full"], full, pad)
    with (
        mock.patch.object(steps, "_kernel", kernel),
        mock.patch.object(grids, "points_at", points_at),
        mock.patch.object(grids, "points", points),
    ):
        t, ds = best_times(cfgs, repeats)
    return {k: wall for k, (wall, _) in t.items()}, {k: d["computed"].values for k, d in ds.items()}


def write_free_times(cfgs: dict, repeats: int) -> dict:
    """Best wall seconds of each config's steps run (as :func:`round_times`) with the walker but
    with ``pipeline.store.write_tile`` and ``mark_complete`` made no-ops: the store gets its template
    and nothing else. What the run would take if storing tiles cost nothing -- an upper bound for
    any faster store, not a usable run."""
    from unittest import mock

    from pipeline import store
    from pipeline.engine import tiles

    noop = lambda *args, **kw: None  # noqa: E731
    with mock.patch.object(tiles, "write_tile", noop), mock.patch.object(store, "mark_complete", noop):
        t, _ = round_times(cfgs, repeats)
    return {k: wall for k, (wall, _) in t.items()}


def kernel_seconds(cfg, sets: dict, rounds: int = 2) -> dict:
    """Best seconds of the kernel alone (``walker.count_steps``, all cores, the steps stage's capture)
    on each boolean grid of ``sets``, over ``rounds`` rounds that each time every set in turn, so
    that a slow spell of the machine lands on all of them alike."""
    import walker
    from pipeline.config import grids, integrator_settings
    from pipeline.stages.steps import capture_for

    th, dth = (x.ravel() for x in grids.points(cfg["grid"]))
    capture = capture_for(cfg, _attractor_path(cfg))  # the steps stage's own (orbit or samples)
    settings = integrator_settings(cfg["integrator"])
    order = np.random.default_rng(0).permutation(th.size)  # spread the costly points over the cores
    best = dict.fromkeys(sets, float("inf"))
    for _ in range(rounds):
        for k, mask in sets.items():
            idx = order[mask.ravel()[order]]
            t0 = time.perf_counter()
            walker.count_steps(
                th[idx], dth[idx], cfg["gamma"], cfg["steps"]["n_max"], settings=settings, capture=capture
            )
            best[k] = min(best[k], time.perf_counter() - t0)
    return best


def edge_set(full) -> np.ndarray:
    """The points with an 8-neighbour of another label in the full grid (both sides of every
    boundary): what any refinement that computes both sides of every boundary must compute."""
    from walker.refine import labels, unresolved_pairs

    lab = labels(full["steps"].values, full["fall"].values)
    return unresolved_pairs(lab, np.zeros(lab.shape, bool))  # nothing computed: every boundary point


def excess_parts(edge, computed, refine, chunk) -> dict:
    """The computed points outside the edge set, split into the coarse lattice (rows and columns
    multiples of ``refine``), the tile borders (the rest of each tile's outermost rows and columns)
    and the rest (the levels' centres and midpoints next to no boundary): boolean grids."""
    j, i = (np.arange(n) for n in edge.shape)
    lattice = (j % refine == 0)[:, None] & (i % refine == 0)[None, :]
    rim_j, rim_i = np.isin(j % chunk[0], (0, chunk[0] - 1)), np.isin(i % chunk[1], (0, chunk[1] - 1))
    border = rim_j[:, None] | rim_i[None, :]
    extra = computed & ~edge
    return {
        "lattice": extra & lattice,
        "border": extra & border & ~lattice,
        "rest": extra & ~border & ~lattice,
    }


def kernel_times(cfg, full, computed: dict, rounds: int, parts: dict | None = None) -> dict:
    """One timing pass (:func:`kernel_seconds`) over every point, :func:`edge_set` and each grid of
    ``computed`` (the points a refined run computed, by case ``(R, M)``) -- and, where ``parts`` gives
    ``(refine, chunk)`` for a case, its :func:`excess_parts` too. Returns ``{key: (seconds,
    points)}``, keys ``"every"``, ``"edge"``, each case, and ``(case, part)``."""
    edge = edge_set(full)
    sets = {"every": np.ones(edge.shape, bool), "edge": edge, **computed}
    for c, (refine, chunk) in (parts or {}).items():
        sets.update({(c, k): v for k, v in excess_parts(edge, computed[c], refine, chunk).items()})
    t = kernel_seconds(cfg, sets, rounds)
    return {k: (t[k], int(mask.sum())) for k, mask in sets.items()}


def _breakdown_row(times, c) -> str:
    """The ``--breakdown`` line of refined case ``c``: kernel seconds (points) on every point, the edge
    set, the points the run computed, and its excess parts."""
    keys = [("every", "every"), ("edge", "edge"), ("computed", c)]
    keys += [(k, (c, k)) for k in ("lattice", "border", "rest")]
    part = ", ".join(f"{name} {times[k][0]:.2f} ({times[k][1]:,})" for name, k in keys)
    return f"        kernel s (points): {part}"


def _attractor_path(cfg):
    if not cfg["steps"]["capture"]:
        return None
    from pipeline.engine import stage_key, stage_path

    return stage_path("attractor", cfg, stage_key("attractor", cfg))


def _wrong(full, ds) -> np.ndarray:
    """Where ``ds`` differs from the full run in ``steps``, ``fall`` or ``in_basin``."""
    return (
        (full["steps"].values != ds["steps"].values)
        | (full["fall"].values != ds["fall"].values)
        | (full["in_basin"].values != ds["in_basin"].values)
    )


def _wrong_features(full, ref, chunk) -> list[str]:
    """A line on the points the refined grid got wrong (none: no line): how many, in how many
    8-connected features, the largest, and how many features touch a tile border (the seam case)."""
    from scipy.ndimage import label

    wrong = _wrong(full, ref)
    if not wrong.any():
        return []
    feat, n = label(wrong, structure=np.ones((3, 3)))
    sizes = np.bincount(feat.ravel())[1:]
    j, i = np.arange(wrong.shape[0]) % chunk[0], np.arange(wrong.shape[1]) % chunk[1]
    border = ((j == 0) | (j == chunk[0] - 1))[:, None] | ((i == 0) | (i == chunk[1] - 1))[None, :]
    at_border = np.unique(feat[border & wrong]).size
    return [
        f"        wrong: {int(wrong.sum())} points in {n} features (largest {int(sizes.max())}), "
        f"{at_border} touching a tile border"
    ]


HEADER = (
    "size",
    "gamma",
    "R/M",
    "differ",
    "B differ",
    "computed",
    "full s",
    "ref s",
    "wall x",
    "fullcpu",
    "refcpu",
    "cpu x",
    "end=",
    "in B",
    "kernel",
    "bound",
)
WIDTHS = (6, 7, 6, 9, 9, 9, 7, 7, 7, 7, 7, 7, 5, 6, 7, 7)


def fixed_width(cells) -> str:
    """A row of the printed table: every cell right-aligned in its column."""
    return " ".join(f"{c!s:>{w}}" for c, w in zip(cells, WIDTHS, strict=True))


def _row(size, gamma, margin, full, t_full, ref, t_ref, bound, kernel) -> list:
    """The cells of :data:`HEADER` for one refined case against the full run."""
    differ = _wrong(full, ref)
    d_b = np.mean(full["in_basin"].values != ref["in_basin"].values)
    comp = ref["computed"].values
    same_end = np.array_equal(
        full["theta1_end"].values[comp], ref["theta1_end"].values[comp]
    ) and np.array_equal(full["dtheta1_end"].values[comp], ref["dtheta1_end"].values[comp])
    return [
        f"{size}^2",
        f"{gamma:g}",
        margin,
        f"{np.mean(differ):.3%}",
        f"{d_b:.3%}",
        f"{comp.mean():.2%}",
        f"{t_full[0]:.1f}",
        f"{t_ref[0]:.1f}",
        f"{t_full[0] / t_ref[0]:.2f}x",
        f"{t_full[1]:.1f}",
        f"{t_ref[1]:.1f}",
        f"{t_full[1] / t_ref[1]:.2f}x",
        "yes" if same_end else "NO",
        f"{full['in_basin'].values.mean():.3f}",
        f"{kernel:.2f}x",
        f"{bound:.2f}x",
    ]


def markdown(rows) -> str:
    """The rows of :func:`measure` as Markdown: a table of the cases, then each case's notes (the
    lines printed under its row) as a list."""
    cases = [r for r in rows if not isinstance(r, str)]
    notes, last = [], None
    for r in rows:
        if isinstance(r, str):
            notes.append(f"- {last[0]}, gamma {last[1]}, R/M {last[2]}: {' '.join(r.split())}")
        else:
            last = r
    return markdown_table(HEADER, cases) + ("\n\n" + "\n".join(notes) if notes else "")


def _audit_row(p, full, ref, t_full, aud, t_aud) -> str:
    """The audit's estimate of the refined grid's disagreement against the one measured (same R, M,
    no audit), and the audited run's own disagreement and speedup."""
    from walker.refine import audit_summary

    a = audit_summary(aud["refine_audit"].values, p)
    return (
        f"        audit p={p:g}: {a.wrong} of {a.drawn} drawn points wrong -> estimated "
        f"{a.grid_fraction:.4%} of the grid (95 % upper {a.grid_fraction_upper:.4%}), measured without "
        f"audit {_wrong(full, ref).mean():.4%}; with the audit: differ {_wrong(full, aud).mean():.4%}, "
        f"computed {aud['computed'].values.mean():.2%}, {t_aud[0]:.1f} s, {t_full[0] / t_aud[0]:.2f}x wall"
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024])
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.011, 0.016, 0.0178, 0.019])
    ap.add_argument("--big", type=int, default=2048, help="extra size run at --big-gammas only (0 = none)")
    ap.add_argument("--big-gammas", type=float, nargs="+", default=[0.011, 0.019])
    ap.add_argument(
        "--chunk",
        type=int,
        default=256,
        help="tile side in both runs (full and refined), capped at size/4 so that a grid has at least "
        "16 tiles",
    )
    ap.add_argument("--big-chunk", type=int, default=512, help="tile side at --big")
    ap.add_argument(
        "--refine", type=int, nargs="+", default=[8], help="grid.refine values (each with every margin)"
    )
    ap.add_argument("--margins", type=int, nargs="+", default=[0, 1], help="grid.refine_margin values")
    ap.add_argument("--no-capture", action="store_true", help="steps.capture=false in both runs")
    ap.add_argument(
        "--no-bound", dest="bound", action="store_false", help="skip the kernel and bound columns"
    )
    ap.add_argument(
        "--repeats", type=int, default=1, help="rounds of runs, every case in turn; best wall, best CPU"
    )
    ap.add_argument(
        "--audit", type=float, default=0.0, help="also run each refined case with grid.refine_audit=P"
    )
    ap.add_argument(
        "--breakdown",
        action="store_true",
        help="a line per refined case: kernel seconds on the edge set, the lattice, the borders, the rest",
    )
    ap.add_argument(
        "--fixed-cost",
        action="store_true",
        help="lines per refined case: the same runs with the walker replaced by a lookup (pipeline cost), "
        "and with the walker but no tile writes (a bound for any faster store)",
    )
    ap.add_argument(
        "--no-write", dest="write", action="store_false", help="print only (no section in docs/benchmarks.md)"
    )
    args = ap.parse_args(argv)

    import walker

    walker.count_steps_serial(np.array([0.2]), np.array([-0.2]), 0.011, 5)  # numba cache
    title = (
        f"cores: {os.cpu_count()}, rotated window, refine (R)={args.refine}, margins (M)={args.margins}, "
        f"capture={'off' if args.no_capture else 'on'}, tiles min({args.chunk}, size/4)^2 "
        f"({args.big_chunk}^2 at {args.big}^2), best of {args.repeats}"
    )
    print(title)
    print(fixed_width(HEADER))
    runs = [(s, g, args.chunk) for s in args.sizes for g in args.gammas]
    if args.big:
        runs += [(args.big, g, args.big_chunk) for g in args.big_gammas]
    caps = []
    for size, chunk in sorted({(s, c) for s, _, c in runs}):
        side = _tile_side(size, chunk)
        if side < chunk:  # say so: the rows do not show the tiles
            caps.append(f"tiles of {chunk}^2 capped at {side}^2 for {size}^2 (at least 16 tiles)")
            print(f"note: {caps[-1]}")
    rows = []
    for size, g, chunk in runs:
        for row in measure(
            size,
            g,
            chunk,
            args.refine,
            args.margins,
            not args.no_capture,
            args.bound,
            args.repeats,
            args.audit,
            args.breakdown,
            args.fixed_cost,
        ):
            rows.append(row)
            print(row if isinstance(row, str) else fixed_width(row), flush=True)
    if args.write:
        body = "; ".join([title, *caps]) + ".\n\n" + markdown(rows)
        print("wrote", write_section("refine", "Boundary refinement against the full grid", body))


if __name__ == "__main__":
    main()
