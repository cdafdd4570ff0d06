"""Rough terrain: the noisy step counter's throughput, the grid map's cost, and the numbers table.

Usage::

    python benchmarks/terrain.py                  # timings -> docs/benchmarks.md (terrain section)
    python benchmarks/terrain.py --table          # Monte Carlo vs Markov chain -> docs/terrain.md
    python benchmarks/terrain.py --table --cases 0.011:0.003 --cells 64 128 --walkers 2000
    python benchmarks/terrain.py --geometry       # dS/dgamma at the gait and B's width along / across it
    python benchmarks/terrain.py --agreement      # adaptive chain vs Monte Carlo -> docs/benchmarks.md
    python benchmarks/terrain.py --agreement --cases 0.016:0.0007@64,1024 --walkers 100000

**Timings** (same run, same points): strides per second of ``walker.noisy_count_steps`` (sigma
0.001) against ``walker.count_steps`` (plain rule, no capture) on a grid of the rotated figure window
at gamma 0.011 (most points fall at once: a mixed load) and on walkers all at the attractor point
(every stride a full one); strides counted as successful strides plus failing ones. Then
``walker.terrain.lifetime_map`` at ``--map-n``^2 points of the rotated window with ``--walkers-map``
walkers each (default 256^2 x 64, as a pipeline stage would call it: the whole window, not a
sub-window, unless ``--map-n`` says otherwise), with its peak resident memory above the baseline.
Both use numba's threads (all cores the machine gives). Times are best of ``--repeats``.

**Table**: :func:`walker.terrain.compare` for each ``gamma:sigma`` case: the Monte Carlo mean
strides to fall from the attractor (``--walkers`` walkers) and the chain's convergence study at
``--cells`` (``--m`` sample points per cell edge, default 1; ``--slopes`` bins), lambda2 and
1 / (1 - lambda2). Writes the markdown table between the ``terrain-table`` markers of docs/terrain.md
(``--no-write``: prints it, and the throughput section of docs/benchmarks.md, only).

**Agreement** (``--agreement``): at each case, :func:`walker.terrain_chain` as the pipeline calls
it, but adaptive (``cells`` = the case's first level -- so the chain starts at a quarter of it --,
``max_cells`` = its last, ``--tol``) against :func:`walker.attractor_lifetime` with ``--walkers``
walkers: the chain's finest mean, its error estimate and whether it says it converged, the relative
difference from the Monte Carlo and the verdict -- ``agrees`` (within ``--tol`` of the Monte Carlo),
``not converged`` (the chain says so), or ``WRONG`` (converged and off by more). Writes its
section (``terrain-agreement``) of docs/benchmarks.md (``--no-write``: prints it only).
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

import numba
import numpy as np

import walker
from walker import terrain

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import markdown_table, write_section  # noqa: E402

GAMMA = 0.011
ROOT = Path(__file__).resolve().parent.parent
# gamma:sigma[@cells,...]: at 0.016 the basin is 2-4x thinner across the noise's direction than at 0.011
# (--geometry), so its chain goes one level finer
CASES = [
    "0.011:0.001",
    "0.011:0.0015",
    "0.011:0.002",
    "0.011:0.003",
    "0.016:0.0007@128,256,512,1024",
    "0.016:0.001@128,256,512,1024",
    "0.016:0.002@128,256,512,1024",
]


def _window(n):
    u = -0.04 + (np.arange(n) + 0.5) * 0.06 / n
    v = 0.2 + (np.arange(n) + 0.5) * 0.8 / n
    uu, vv = np.meshgrid(u, v)
    return walker.from_rotated(uu, vv)


def _best(fn, repeats):
    """Best wall time of ``repeats`` calls, the CPU time (all threads) of that call, the result."""
    best, cpu, out = np.inf, np.inf, None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = time.perf_counter() - t0
        if wall < best:
            best, cpu = wall, time.process_time() - c0
    return best, cpu, out


def _strides(res):
    return int(np.sum(res[0], dtype=np.int64) + np.count_nonzero(res[3]))


def timings(args):
    load0 = os.getloadavg()[0]
    rows = []
    th, dth = _window(args.grid_n)
    z = walker.periodic_orbit(GAMMA, 1).points[0]
    at_a = np.full(args.attractor_walkers, z[0]), np.full(args.attractor_walkers, z[1])
    walker.noisy_count_steps(th[:2, :2], dth[:2, :2], GAMMA, 0.001, 5)  # compile outside the timings
    walker.count_steps(th[:2, :2], dth[:2, :2], GAMMA, 5)
    for name, pts, n_max in (
        (f"window {args.grid_n}^2, n_max {args.n_max}", (th, dth), args.n_max),
        (
            f"{args.attractor_walkers} walkers at the fixed point, n_max {args.n_max_attractor}",
            at_a,
            args.n_max_attractor,
        ),
    ):
        t_d, c_d, r_d = _best(lambda p=pts, n=n_max: walker.count_steps(*p, GAMMA, n), args.repeats)
        t_n, c_n, r_n = _best(
            lambda p=pts, n=n_max: walker.noisy_count_steps(*p, GAMMA, 0.001, n, seed=1), args.repeats
        )
        s_d, s_n = _strides(r_d), _strides(r_n)
        rows.append((name, s_d, s_d / t_d, s_d / c_d, s_n, s_n / t_n, s_n / c_n, (s_n / t_n) / (s_d / t_d)))
        print(
            f"{name}: count_steps {s_d / t_d:.3e} strides/s ({s_d / c_d:.3e} per CPU s), "
            f"noisy {s_n / t_n:.3e} strides/s ({s_n / c_n:.3e} per CPU s)",
            flush=True,
        )
    mth, mdth = _window(args.map_n)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0, c0 = time.perf_counter(), time.process_time()
    res = terrain.lifetime_map(mth, mdth, GAMMA, 0.001, args.walkers_map, 50, seed=0)
    t_map, c_map = time.perf_counter() - t0, time.process_time() - c0
    peak = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) / 1024.0
    n_pts = mth.size
    print(
        f"map {args.map_n}^2 x {args.walkers_map}: {t_map:.1f} s (CPU {c_map:.1f} s), "
        f"{res.strides / t_map:.3e} strides/s, "
        f"peak RSS +{peak:.0f} MiB",
        flush=True,
    )
    lines = [
        f"numba threads {numba.get_num_threads()}; gamma = {GAMMA}, sigma = 0.001 for the noisy counter;",
        "strides = successful strides + failing ones; best of "
        f"{args.repeats} runs, same points in the same run for both counters.",
        "",
        f"The machine is shared: 1-minute load average {load0:.1f} before and {os.getloadavg()[0]:.1f} after "
        "(2 cores), so wall-clock rates are what this process got, not what the cores can do. CPU time",
        "is the process time of all its threads (numba's idle threads spin, which it counts too).",
        "",
        "| points | count_steps: strides | strides/s | per CPU s | noisy_count_steps: strides | strides/s | "
        "per CPU s | noisy / plain (wall) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {n} | {sd:,} | {a:.3e} | {ca:.3e} | {sn:,} | {b:.3e} | {cb:.3e} | {r:.2f} |"
        for n, sd, a, ca, sn, b, cb, r in rows
    ]
    lines += [
        "",
        f"`walker.terrain.lifetime_map` on {args.map_n}^2 points of the rotated window x {args.walkers_map} "
        f"walkers ({n_pts * args.walkers_map:,} walkers, n_survive 50, n_max 32767): **{t_map:.1f} s** wall "
        f"({c_map:.1f} s CPU), "
        f"{res.strides:,} strides ({res.strides / t_map:.3e} strides/s), peak resident memory "
        f"+{peak:.0f} MiB above the interpreter's; mean steps over the window {np.mean(res.mean_steps):.3f}, "
        f"points with P(steps >= 50) > 0: {np.count_nonzero(res.p_survive)}.",
    ]
    if args.no_write:
        print("\n".join(lines))
        return
    write_section("terrain", "Rough terrain (walker.terrain)", "\n".join(lines))


def geometry(args):
    """How far a slope change moves the gait, against the basin's width there (docs/terrain.md)."""
    t = np.linspace(-0.1, 0.1, 40001)
    for g, period in ((0.011, 1), (0.016, 2)):
        for z in walker.periodic_orbit(g, period).points:
            h = 1e-5
            up, down = walker.stride(z[0], z[1], g + h), walker.stride(z[0], z[1], g - h)
            d = np.array([up[0] - down[0], up[1] - down[1]]) / (2 * h)
            e = d / np.linalg.norm(d)
            widths = []
            for direction in (e, np.array([-e[1], e[0]])):
                pts = z + t[:, None] * direction
                inside = walker.count_steps(pts[:, 0], pts[:, 1], g, args.n_max)[0] >= args.n_max
                mid = t.size // 2
                lo = mid - np.argmin(inside[mid::-1]) + 1 if not inside[: mid + 1].all() else 0
                hi = mid + np.argmin(inside[mid:]) - 1 if not inside[mid:].all() else t.size - 1
                widths.append((t[lo], t[hi]))
            print(
                f"gamma {g} orbit point ({z[0]:.5f}, {z[1]:.5f}): dS/dgamma = ({d[0]:.3f}, {d[1]:.3f}) "
                f"(|.| = {np.linalg.norm(d):.2f} rad/rad); B ({args.n_max} steps) along it "
                f"[{widths[0][0]:+.5f}, {widths[0][1]:+.5f}], "
                f"across it [{widths[1][0]:+.5f}, {widths[1][1]:+.5f}] (rad, from the orbit point)"
            )


def _table_row(c):
    cv = c.chain
    cells = []
    cells += [
        str(c.gamma),
        str(c.sigma),
        f"{c.mc_mean:.3f} +- {c.mc_sem:.3f}",
        " / ".join(map(str, cv.cells)),
    ]
    cells += [" / ".join(f"{m:.2f}" for m in cv.mean), f"{cv.mean[-1]:.2f} +- {cv.error:.2f}"]
    cells += [
        f"{cv.order:.1f}",
        f"{cv.extrapolated:.2f}",
        f"{c.difference:+.2f}",
        "yes" if c.agrees else "no",
    ]
    cells += [f"{cv.lambda2[-1]:.5f} +- {cv.lambda2_error:.5f}", f"{cv.relaxation[-1]:.2f}"]
    cells += [f"{c.mc_decay:.5f} +- {c.mc_decay_sem:.5f}", str(cv.n_states[-1]), f"{cv.p_escape[-1]:.1e}"]
    cells += [f"{c.mc_seconds + cv.seconds.sum():.0f}"]
    return "| " + " | ".join(cells) + " |"


def _case(case, default_cells):
    pair, _, levels = case.partition("@")
    g, sig = (float(x) for x in pair.split(":"))
    return g, sig, (tuple(int(c) for c in levels.split(",")) if levels else tuple(default_cells))


def table(args):
    rows = []
    t_all = time.perf_counter()
    for case in args.cases:
        g, s, cells = _case(case, args.cells)
        t0 = time.perf_counter()
        c = terrain.compare(g, s, args.walkers, cells, args.m, args.slopes, seed=args.seed, workers=2)
        cv = c.chain
        levels = ", ".join(f"{m:.2f}" for m in cv.mean)
        print(
            f"gamma {g} sigma {s}: MC {c.mc_mean:.3f} +- {c.mc_sem:.3f}; chain {levels} (err {cv.error:.3f}, "
            f"order {cv.order:.2f}, Richardson {cv.extrapolated:.2f}); lambda2 {cv.lambda2[-1]:.5f}, "
            f"1/(1-lambda2) {cv.relaxation[-1]:.2f} (MC decay {c.mc_decay:.5f} +- {c.mc_decay_sem:.5f}); "
            f"states {cv.n_states[-1]}, escape {cv.p_escape[-1]:.1e}; agrees {c.agrees}; "
            f"{time.perf_counter() - t0:.0f} s",
            flush=True,
        )
        rows.append(c)
    elapsed = time.perf_counter() - t_all
    head = [
        f"numba threads {numba.get_num_threads()}; {elapsed / 60:.1f} min. Monte Carlo: {args.walkers} "
        "walkers from the attractor (spread evenly "
        f"over its points), seed {args.seed}. Chain: m = {args.m}, {args.slopes} slope bins; 'error' = "
        "|last - previous level|.",
        "",
        "| gamma | sigma | MC mean +- sem (steps) | cells per axis | chain by level (steps) | "
        "chain (finest) +- error | order | Richardson | chain - MC | agrees | lambda2 +- error | "
        "1/(1-lambda2) | MC decay q +- sem | states | P(escape) | seconds |",
        "| " + " | ".join(["---"] * 16) + " |",
    ]
    body = [_table_row(c) for c in rows]
    if args.no_write:
        print("\n".join(head + body))
    else:
        write_section("terrain-table", None, "\n".join(head + body), page=ROOT / "docs" / "terrain.md")
    print(f"table: {elapsed:.0f} s")


def agreement(args):
    """The chain as the pipeline runs it (adaptive here) against the Monte Carlo, at every case."""
    rows, wrong = [], 0
    for case in args.cases:
        g, sig, levels = _case(case, args.cells)
        t0 = time.perf_counter()
        mc = terrain.attractor_lifetime(g, sig, args.walkers, seed=args.seed)
        t_mc = time.perf_counter() - t0
        ch = walker.terrain_chain(
            g, sig, levels[0], args.m, args.slopes, tol=args.tol, max_cells=levels[-1], workers=2
        )
        rel = (ch.level_mean[-1] - mc.mean) / mc.mean
        if abs(rel) <= args.tol:
            verdict = "agrees"
        elif not ch.converged:
            verdict = "not converged"
        else:
            verdict, wrong = "WRONG", wrong + 1
        by_level = " / ".join(f"{c}: {v:.2f}" for c, v in zip(ch.cells[:, 0], ch.level_mean, strict=True))
        rows.append(
            (
                g,
                sig,
                f"{mc.mean:.3f} +- {mc.sem:.3f}",
                by_level,
                f"{ch.level_mean[-1]:.2f} +- {ch.error:.2f}",
                f"{ch.order:.1f}",
                "yes" if ch.converged else "no",
                ch.cells_needed,
                f"{100 * rel:+.2f} %",
                verdict,
                ch.n_states,
                f"{t_mc:.0f} / {ch.seconds:.0f}",
            )
        )
        print(" | ".join(map(str, rows[-1])), flush=True)
    header = (
        "gamma",
        "sigma",
        "MC mean +- sem (steps)",
        "chain by level (cells: steps)",
        "chain +- error",
        "order",
        "converged",
        "cells needed",
        "chain - MC",
        "verdict",
        "states",
        "seconds (MC / chain)",
    )
    body = "\n\n".join(
        [
            f"`walker.terrain_chain(gamma, sigma, cells, m={args.m}, n_slopes={args.slopes}, tol={args.tol}, "
            "max_cells=...)` (cells and max_cells: the first and last level of the case; the chain "
            "starts at a quarter of cells and doubles while not converged) against "
            f"`walker.attractor_lifetime` with {args.walkers} walkers (seed {args.seed}). 'error' is "
            "the chain's estimate max(|M_L - M_L-1|, |M_L-1 - M_L-2| / 4), 'converged' that it is at most "
            f"{args.tol:g} of the mean with an observed order >= 1 (walker.terrain.chain). Verdict: "
            f"'agrees' within {100 * args.tol:g} % of the Monte Carlo, 'not converged' when the chain says "
            f"so, 'WRONG' when it claims convergence and is off by more: {wrong} of {len(rows)}.",
            markdown_table(header, rows),
        ]
    )
    if args.no_write:
        print(body)
    else:
        write_section("terrain-agreement", "Rough terrain: the Markov chain against the Monte Carlo", body)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table", action="store_true", help="the Monte Carlo / Markov chain table instead")
    ap.add_argument("--geometry", action="store_true", help="slope sensitivity of the gait vs basin width")
    ap.add_argument(
        "--agreement", action="store_true", help="adaptive chain vs Monte Carlo -> docs/benchmarks.md"
    )
    ap.add_argument("--tol", type=float, default=0.02, help="the chain's convergence tolerance (relative)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--grid-n", type=int, default=128)
    ap.add_argument("--n-max", type=int, default=200)
    ap.add_argument("--attractor-walkers", type=int, default=20000)
    ap.add_argument("--n-max-attractor", type=int, default=100)
    ap.add_argument("--map-n", type=int, default=256)
    ap.add_argument("--walkers-map", type=int, default=64)
    ap.add_argument("--cases", nargs="+", default=CASES, help="gamma:sigma pairs")
    ap.add_argument("--walkers", type=int, default=100000)
    ap.add_argument("--cells", type=int, nargs="+", default=[64, 128, 256, 512])
    ap.add_argument("--slopes", type=int, default=64)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--m", type=int, default=1, help="sample points per cell edge of the chain")
    ap.add_argument("--no-write", action="store_true", help="print the table, leave docs/terrain.md alone")
    args = ap.parse_args(argv)
    if args.geometry:
        geometry(args)
    elif args.agreement:
        agreement(args)
    elif args.table:
        table(args)
    else:
        timings(args)


if __name__ == "__main__":
    main()
