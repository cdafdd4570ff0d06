"""Throughput of the stride map and of step counting: lanes vs the single-point kernel, scipy, threads.

Usage: ``python benchmarks/stride.py [--points 2000] [--scipy-points 100] [--n-max 50] [--repeats 7]
[--baseline-ref main] [--no-write]``

On random points of the rotated figure window (u in [-0.04, 0.02], v in [0.2, 1]) at gamma = 0.011
it prints, and writes to ``docs/benchmarks.md`` (its own section, between the ``stride`` markers,
with the date, the machine and the command):

- ``walker.stride`` (the single-point kernel, one core): strides per second over the points that need
  integration, and microseconds per full stride (points that take a step);
- the tests' scipy reference (``tests/reference.py``: ``solve_ivp`` DOP853 on the paper's equations,
  rtol = atol = 1e-10 by default, scipy's own step control) on a subset, scaled per stride; the
  ratio; and the disagreement with walker on that subset (fall codes included);
- ``count_steps_serial`` (one core) with the lane engine (``kernel="lanes"``), the single-point
  kernel (``kernel="scalar"``) and both kernels as they were at ``--baseline-ref`` (default: the
  merge base with ``main``, extracted with ``git archive``; the single-point kernel alone where that
  commit has no lanes), measured side by side (alternating,
  best of ``--repeats``): microseconds per full stride on points of the basin (every stride is a full
  step: ``n_max`` each, no capture) and per stride integrated on a window sample; the ratios (target
  >= 2x, <= 4 us);
- the lane engine's ``count_steps`` (numba ``prange``) on 1 and 2 threads, and the speedup;
- ``noisy_count_steps`` (sigma = ``--sigma``) against ``count_steps`` (both lanes, one core) on the
  same window sample, and on the basin points with a noise too small to change the strides taken:
  strides per second of each.

Every ratio compares timings taken in the same run, interleaved, best of N; one-thread timings are
the thread's CPU time (``time.thread_time``), which a shared machine disturbs far less than wall
time; the 1- vs 2-thread comparison needs wall time.
"""

from __future__ import annotations

import argparse
import inspect
import math
import os
import sys
import time

import numba
import numpy as np
from _report import markdown_table, write_section
from _timing import interleaved

import walker
from walker import FALL_BACKWARD, FALL_INVALID, FALL_NONE
from walker.paper import GAMMA_MAIN as GAMMA
from walker.paper import ROTATED_WINDOW

# The scipy side is the tests' independent reference (tests/reference.py): one model of the walker
# in scipy, the one the tests check the kernel against.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
from reference import ref_stride  # noqa: E402


def scipy_stride(theta1, dtheta1, gamma, rtol):
    """S by the reference at ``rtol = atol``, with scipy's own step control (no bound on the step,
    as one would write it for speed; the tests bound it for the grazes)."""
    return ref_stride(theta1, dtheta1, gamma, rtol=rtol, atol=rtol, max_step=math.inf)


def _strides(steps, fall):
    """Strides integrated for ``count_steps`` results (no capture): every step taken plus each
    failing stride not decided at t = 0 (backward falls are counted as decided at t = 0)."""
    decided = (fall == FALL_NONE) | (fall == FALL_BACKWARD) | (fall == FALL_INVALID)
    return int(np.sum(steps, dtype=np.int64)) + int(np.sum(~decided))


def _baseline_walker(ref):
    """walker as it was at the merge base of HEAD and ``ref`` (``git archive`` into a temporary
    package ``walker_base``), and that commit's short hash; None where git or the ref is missing."""
    import importlib
    import subprocess
    import tempfile

    if not ref:
        return None
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        base = subprocess.run(
            ["git", "-C", root, "merge-base", "HEAD", ref], check=True, capture_output=True, text=True
        ).stdout.strip()
        # one directory per commit, kept: numba's cache of its kernels lives next to them
        tmp = os.path.join(tempfile.gettempdir(), f"walker_base_{base[:12]}")
        if not os.path.isdir(os.path.join(tmp, "walker_base")):
            os.makedirs(tmp, exist_ok=True)
            tar = subprocess.run(
                ["git", "-C", root, "archive", base, "walker"], check=True, capture_output=True
            ).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
            os.rename(os.path.join(tmp, "walker"), os.path.join(tmp, "walker_base"))
    except (OSError, subprocess.CalledProcessError):
        print(f"(no baseline: git merge-base HEAD {ref} failed)")
        return None
    sys.path.insert(0, tmp)
    return importlib.import_module("walker_base"), base[:8]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", type=int, default=2000)
    p.add_argument("--scipy-points", type=int, default=100)
    p.add_argument("--count-points", type=int, default=20000, help="window sample of the count_steps timings")
    p.add_argument("--basin-points", type=int, default=1000, help="basin points (n_max full strides each)")
    p.add_argument(
        "--baseline-ref",
        default="main",
        help="git ref whose single-point kernel is timed too (its merge base with HEAD; '' to skip)",
    )
    p.add_argument("--n-max", type=int, default=50)
    p.add_argument("--sigma", type=float, default=0.001, help="slope noise of the noisy_count_steps timing")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--scipy-rtol", type=float, default=1e-10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-write", action="store_true", help="print only; leave docs/benchmarks.md alone")
    a = p.parse_args(argv)
    rows = []  # (quantity, value) for docs/benchmarks.md

    def out(line, key=None, value=None):
        print(line, flush=True)
        if key is not None:
            rows.append((key, value))

    rng = np.random.default_rng(a.seed)
    (u_lo, u_hi), (v_lo, v_hi) = ROTATED_WINDOW
    th, dth = walker.from_rotated(rng.uniform(u_lo, u_hi, a.points), rng.uniform(v_lo, v_hi, a.points))
    out(f"{a.points} random points of the rotated window, gamma = {GAMMA}; numba {numba.__version__}")

    # Warm-up: compile (or load from the cache) every kernel used below.
    walker.stride(th[:4], dth[:4], GAMMA)
    for kernel in ("lanes", "scalar"):
        walker.count_steps(th[:4], dth[:4], GAMMA, 2, kernel=kernel)
        walker.count_steps_serial(th[:4], dth[:4], GAMMA, 2, kernel=kernel)
    walker.noisy_count_steps_serial(th[:4], dth[:4], GAMMA, a.sigma, 2)

    _, _, t_all, f_all = walker.stride(th, dth, GAMMA)
    integ = f_all != FALL_BACKWARD  # the rest is decided at t = 0 from the stance energy
    stepped = f_all == FALL_NONE
    ti, dti = th[integ], dth[integ]
    ts, dts = th[stepped], dth[stepped]
    best = interleaved(
        {"int": lambda: walker.stride(ti, dti, GAMMA), "step": lambda: walker.stride(ts, dts, GAMMA)},
        a.repeats,
    )
    rate_int = ti.size / best["int"]
    us_stride = 1e6 * best["step"] / ts.size
    out("\nwalker.stride (single-point kernel, 1 thread):")
    out(f"  integrating points: {rate_int:12.0f} strides/s  ({1e6 / rate_int:.2f} us per stride)")
    out(
        f"  full strides      : {us_stride:.2f} us per full stride "
        f"(mean step time {t_all[stepped].mean():.2f})",
        "walker.stride (single-point kernel), us per full stride",
        f"{us_stride:.2f}",
    )

    # scipy on a subset of the integrating points, scaled to strides per second.
    m = min(a.scipy_points, ti.size)
    sub = np.linspace(0, ti.size - 1, m).astype(int)
    t0 = time.thread_time()
    sp = np.array([scipy_stride(float(ti[i]), float(dti[i]), GAMMA, a.scipy_rtol) for i in sub])
    t_sp = time.thread_time() - t0
    rate_sp = m / t_sp
    k1, k2, kt, kf = walker.stride(ti[sub], dti[sub], GAMMA)
    sf = sp[:, 3].astype(int)
    both = (kf == FALL_NONE) & (sf == FALL_NONE)
    ds = max(np.abs(k1[both] - sp[both, 0]).max(initial=0.0), np.abs(k2[both] - sp[both, 1]).max(initial=0.0))
    dt = np.abs(kt - sp[:, 2]).max()
    out(f"\nscipy reference (DOP853, rtol = atol = {a.scipy_rtol:g}), {m} integrating points, scaled:")
    out(f"  {rate_sp:12.1f} strides/s  ({1e6 / rate_sp:.0f} us per stride)")
    out(
        f"  walker.stride / scipy per core: {rate_int / rate_sp:.0f}x  (target >= 300x)",
        f"walker.stride / scipy reference (rtol {a.scipy_rtol:g}) per core",
        f"{rate_int / rate_sp:.0f}x",
    )
    out(
        f"  disagreement on those {m}: max |dS| = {ds:.1e}, max |d step time| = {dt:.1e}, "
        f"classification mismatches = {int((kf != sf).sum())}"
    )

    # count_steps: lanes against the single-point kernel, one core, side by side; and against the
    # single-point kernel as it was before the lanes (the branch point with --baseline-ref).
    base = _baseline_walker(a.baseline_ref)
    cth, cdth = walker.from_rotated(
        rng.uniform(u_lo, u_hi, a.count_points), rng.uniform(v_lo, v_hi, a.count_points)
    )
    steps, _, _, cfall = walker.count_steps(cth, cdth, GAMMA, a.n_max)
    total = _strides(steps, cfall)
    basin = np.nonzero(steps == a.n_max)[0][: a.basin_points]
    bth, bdth = cth[basin], cdth[basin]
    n_full = basin.size * a.n_max
    kernels = {
        "lanes": lambda *x: walker.count_steps_serial(*x),
        "single-point": lambda *x: walker.count_steps_serial(*x, kernel="scalar"),
    }
    if base is not None:
        base_mod, base_name = base
        if "kernel" in inspect.signature(base_mod.count_steps_serial).parameters:  # lanes there too
            kernels[f"lanes at {base_name}"] = lambda *x: base_mod.count_steps_serial(*x)
            kernels[f"single-point at {base_name}"] = lambda *x: base_mod.count_steps_serial(
                *x, kernel="scalar"
            )
        else:
            kernels[f"single-point at {base_name}"] = lambda *x: base_mod.count_steps_serial(*x)
    for fn in kernels.values():
        fn(bth[:4], bdth[:4], GAMMA, 2)  # compile or load
    fns = {}
    for name, fn in kernels.items():
        fns[("basin", name)] = lambda fn=fn: fn(bth, bdth, GAMMA, a.n_max)
        fns[("window", name)] = lambda fn=fn: fn(cth, cdth, GAMMA, a.n_max)
    best = interleaved(fns, a.repeats)
    out(
        f"\ncount_steps_serial, 1 thread, n_max = {a.n_max}, lanes: {walker.lanes.GROUPS} groups of "
        f"{walker.lanes.LANES} (targets: lanes >= 2x the single-point kernel, <= 4 us a stride):"
    )
    for what, n_str, label in (
        ("basin", n_full, f"{basin.size} basin points ({n_full} full strides)"),
        ("window", total, f"{a.count_points} window points ({total} strides integrated)"),
    ):
        us = {name: 1e6 * best[(what, name)] / n_str for name in kernels}
        out(f"  {label}:")
        for name, v in us.items():
            ratio = "" if name == "lanes" else f"  (lanes {v / us['lanes']:.2f}x faster)"
            out(f"    {name:28s} {v:.2f} us per stride{ratio}")
            rows.append((f"{label}: {name}, us per stride", f"{v:.2f}"))
            if name != "lanes":
                rows.append((f"{label}: lanes / {name} speed", f"{v / us['lanes']:.2f}x"))

    # The lane engine on 1 and 2 threads (alternating, so that load from other processes hits both
    # alike): wall time, which is what threads buy, so this ratio suffers most from a busy machine.
    nthreads = numba.get_num_threads()
    res = {}
    for _ in range(a.repeats):
        for n in (1, 2):
            if n > numba.config.NUMBA_NUM_THREADS:
                continue
            numba.set_num_threads(n)
            t0 = time.perf_counter()
            walker.count_steps(cth, cdth, GAMMA, a.n_max)
            res[n] = min(res.get(n, math.inf), time.perf_counter() - t0)
    numba.set_num_threads(nthreads)
    out(f"\ncount_steps (lanes, numba prange), {a.count_points} window points, {total} strides:")
    for n, t in res.items():
        out(
            f"  {n} thread(s): {t:.3f} s  ({total / t:.0f} strides/s)",
            f"count_steps lanes, {n} thread(s), strides/s",
            f"{total / t:.0f}",
        )
    if 1 in res and 2 in res:
        out(
            f"  speedup 2 threads / 1 thread: {res[1] / res[2]:.2f}x  (target >= 1.8x)",
            "count_steps lanes, speedup 2 threads / 1 thread",
            f"{res[1] / res[2]:.2f}x",
        )

    # Rough terrain against the deterministic map, both on the lane engine, one core: on the window
    # sample (noise changes which strides are taken), and on the basin points with a slope noise too
    # small to make them fall (the same full strides: the cost of drawing the slopes alone).
    ns, _, _, nf = walker.noisy_count_steps_serial(cth, cdth, GAMMA, a.sigma, a.n_max, seed=1)
    n_total = _strides(ns, nf)
    tiny = 1e-9
    bs, _, _, bf = walker.noisy_count_steps_serial(bth, bdth, GAMMA, tiny, a.n_max, seed=1)
    b_total = _strides(bs, bf)
    best = interleaved(
        {
            "det": lambda: walker.count_steps_serial(cth, cdth, GAMMA, a.n_max),
            "noisy": lambda: walker.noisy_count_steps_serial(cth, cdth, GAMMA, a.sigma, a.n_max, seed=1),
            "det basin": lambda: walker.count_steps_serial(bth, bdth, GAMMA, a.n_max),
            "noisy basin": lambda: walker.noisy_count_steps_serial(bth, bdth, GAMMA, tiny, a.n_max, seed=1),
        },
        a.repeats,
    )
    r_det, r_noisy = total / best["det"], n_total / best["noisy"]
    rb_det, rb_noisy = n_full / best["det basin"], b_total / best["noisy basin"]
    out("\nnoisy_count_steps vs count_steps, lanes, 1 thread:")
    out(
        f"  {a.count_points} window points, sigma = {a.sigma:g}: deterministic {r_det:.0f} strides/s "
        f"({total} strides), noisy {r_noisy:.0f} strides/s ({n_total} strides): {r_noisy / r_det:.2f}"
    )
    out(
        f"  {basin.size} basin points, sigma = {tiny:g} (the same full strides): deterministic "
        f"{rb_det:.0f} strides/s, noisy {rb_noisy:.0f} strides/s ({b_total} strides): {rb_noisy / rb_det:.2f}"
    )
    rows.append((f"window points: noisy_count_steps_serial (sigma {a.sigma:g}), strides/s", f"{r_noisy:.0f}"))
    rows.append(("window points: count_steps_serial, strides/s", f"{r_det:.0f}"))
    rows.append(
        (
            f"basin points: noisy (sigma {tiny:g}) / deterministic strides per second",
            f"{rb_noisy / rb_det:.2f}",
        )
    )
    out("\n(times are the best of a few interleaved repeats on a shared machine: ratios are what counts)")

    if not a.no_write:
        body = (
            f"gamma = {GAMMA}, n_max = {a.n_max}; best of {a.repeats} interleaved repeats; one-thread "
            "timings are the thread's CPU time, the thread scaling wall time; numpy "
            f"{np.__version__}; load average at the end {', '.join(f'{x:.1f}' for x in os.getloadavg())} "
            "(a shared machine).\n\n" + markdown_table(("quantity", "value"), rows)
        )
        print("wrote", write_section("stride", "Stride kernel (`benchmarks/stride.py`)", body))


if __name__ == "__main__":
    main()
