"""Print the numbers of the crisis issue: the period-doubling cascade, the boundary crisis, transient chaos.

Run: ``NUMBA_CACHE_DIR=/tmp/nc python benchmarks/crisis_numbers.py`` (about a minute on one core).
Prints gamma_1..gamma_n (flips 1 -> 2 -> ... of the long gait), the Feigenbaum ratios, the crisis bracket
with its criterion, and the exponent alpha of the mean transient lifetime above the crisis; then writes
them as tables into ``docs/benchmarks.md`` (section ``crisis``; ``--no-write``: print only).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _report import markdown_table, write_section

from walker import FALL_CAUSES, wcs
from walker.attractor import attractor, perturbed_starts
from walker.bifurcation import escape_paths, fit_lifetime_exponent, locate_crisis, transient_lifetimes
from walker.doubling import period_doubling_cascade


def cascade_numbers(n_flips, md):
    c = period_doubling_cascade(n_flips)
    rows = []
    for k, (g, b) in enumerate(zip(c.gammas, c.bifurcations, strict=True), start=1):
        m = b.orbit.multipliers
        print(
            f"gamma{k} = {g:.12f}  (period {b.period} -> {2 * b.period}; multipliers {m[0].real:+.10f}, "
            f"{m[1].real:+.3e}; theta1 = {b.orbit.points[0, 0]:.10f})"
        )
        rows.append(
            (
                f"gamma{k}",
                f"{g:.12f}",
                f"{b.period} -> {2 * b.period}",
                f"{m[0].real:+.10f}, {m[1].real:+.3e}",
            )
        )
    md.append("Period doublings of the long gait:\n\n")
    md.append(markdown_table(("flip", "gamma", "period", "multipliers (real parts)"), rows) + "\n\n")
    for k, r in enumerate(c.ratios, start=1):
        print(f"Feigenbaum ratio (gamma{k + 1} - gamma{k}) / (gamma{k + 2} - gamma{k + 1}) = {r:.6f}")
        md.append(f"- Feigenbaum ratio (gamma{k + 1} - gamma{k}) / (gamma{k + 2} - gamma{k + 1}) = {r:.6f}\n")
    return c


def crisis_numbers(args, md):
    c = locate_crisis(
        args.gamma_ref,
        args.gamma_ref,
        args.gamma_ref + 1e-4,
        tol=args.tol,
        n_steps=args.n_steps,
        n_seeds=args.n_seeds,
    )
    print(f"gamma_c in [{c.lo:.10f}, {c.hi:.10f}] (width {c.hi - c.lo:.1e})")
    print(f"  criterion: {c.criterion}; true at lo, fails at hi")
    md.append(
        f"\nBoundary crisis: gamma_c in [{c.lo:.10f}, {c.hi:.10f}] (width {c.hi - c.lo:.1e}); criterion: "
        f"{c.criterion}, true at the low end, failing at the high end.\n\n"
    )
    return c


def lifetime_numbers(crisis, args, md):
    gc = 0.5 * (crisis.lo + crisis.hi)
    ref = attractor(crisis.lo, 2000, 4000, seed=0)
    starts = perturbed_starts(ref.points, args.n_starts, 1e-9, seed=1)
    dist = np.logspace(args.log_dist_min, args.log_dist_max, args.n_gammas)
    means, rows = [], []
    for d in dist:
        life = transient_lifetimes(gc + d, starts, args.n_max)
        censored = int(np.sum(life >= args.n_max))
        means.append(life.mean())
        err = life.std() / np.sqrt(life.size)
        print(
            f"  gamma - gamma_c = {d:.3e}: mean lifetime {life.mean():9.1f} +- {err:6.1f} "
            f"steps ({life.size} starts on the attractor at {crisis.lo:.8f}, {censored} censored)"
        )
        rows.append((f"{d:.3e}", f"{life.mean():.1f} +- {err:.1f}", life.size, censored))
    md.append(f"Transient lifetimes above the crisis (starts on the attractor at {crisis.lo:.8f}):\n\n")
    md.append(markdown_table(("gamma - gamma_c", "mean lifetime (steps)", "starts", "censored"), rows))
    md.append("\n\n")
    md.append(escape_summary(gc + dist[-1], ref, starts[:50]))
    slopes = -np.diff(np.log(means)) / np.diff(np.log(dist))
    print("  local log-log slopes between neighbours: " + ", ".join(f"{x:.3f}" for x in slopes))
    md.append("Local log-log slopes between neighbours: " + ", ".join(f"{x:.3f}" for x in slopes) + ".\n\n")
    rows = []
    for label, g0 in (("mid", gc), ("lo", crisis.lo), ("hi", crisis.hi)):
        fit = fit_lifetime_exponent(gc + dist, means, g0)
        print(
            f"alpha = {fit.alpha:.4f} +- {fit.alpha_err:.4f} (gamma_c = bracket {label}; "
            f"C = {np.exp(fit.log_prefactor):.3f}, rms log residual {fit.rms:.3f})"
        )
        rows.append(
            (
                label,
                f"{fit.alpha:.4f} +- {fit.alpha_err:.4f}",
                f"{np.exp(fit.log_prefactor):.3f}",
                f"{fit.rms:.3f}",
            )
        )
    md.append("Lifetime exponent, mean lifetime = C (gamma - gamma_c)^-alpha:\n\n")
    md.append(markdown_table(("gamma_c taken at the bracket's", "alpha", "C", "rms log residual"), rows))
    md.append("\n")


def escape_summary(gamma, ref, starts) -> str:
    """Where orbits leave the attractor just above the crisis (the explanation of the crisis): printed,
    and returned as a Markdown list."""
    ep = escape_paths(gamma, starts, 200000, n_back=6)
    print(f"  escapes at gamma = {gamma:.8f} ({len(starts)} starts):")
    md = [f"Escapes at gamma = {gamma:.8f} ({len(starts)} starts):\n\n"]
    for code, count in zip(*np.unique(ep.causes, return_counts=True), strict=True):
        print(f"    {count} x cause {code}: {FALL_CAUSES[int(code)]}")
        md.append(f"- {count} x cause {code}: {FALL_CAUSES[int(code)]}\n")
    lo, hi = ref.points[:, 0].min(), ref.points[:, 0].max()
    exits, after = [], []
    for path in ep.last_points:
        inside = np.flatnonzero((path[:, 0] >= lo) & (path[:, 0] <= hi))
        if inside.size:
            exits.append(path[inside[-1]])
            after.append(path.shape[0] - 1 - inside[-1])
    exits = np.array(exits)
    print(
        f"    attractor theta1 range [{lo:.4f}, {hi:.4f}]; last point in it before the fall: theta1 "
        f"{exits[:, 0].min():.4f}..{exits[:, 0].max():.4f} (median {np.median(exits[:, 0]):.4f}), "
        f"theta1' - W^cs median {np.median(exits[:, 1] - wcs(exits[:, 0], gamma)):+.4f}"
    )
    print(f"    steps from there to the start of the failing step: {np.bincount(after)}")
    fail = ep.last_points[:, -1]
    print(
        f"    start of the failing step: theta1 {fail[:, 0].min():.4f}..{fail[:, 0].max():.4f}, "
        f"theta1' {fail[:, 1].min():.4f}..{fail[:, 1].max():.4f}"
    )
    md.append(
        f"- attractor theta1 range [{lo:.4f}, {hi:.4f}]; last point in it before the fall: theta1 "
        f"{exits[:, 0].min():.4f}..{exits[:, 0].max():.4f} (median {np.median(exits[:, 0]):.4f}), "
        f"theta1' - W^cs median {np.median(exits[:, 1] - wcs(exits[:, 0], gamma)):+.4f}\n"
        f"- steps from there to the start of the failing step (counts): {np.bincount(after).tolist()}\n"
        f"- start of the failing step: theta1 {fail[:, 0].min():.4f}..{fail[:, 0].max():.4f}, "
        f"theta1' {fail[:, 1].min():.4f}..{fail[:, 1].max():.4f}\n\n"
    )
    return "".join(md)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--flips", type=int, default=5)
    p.add_argument("--gamma-ref", type=float, default=0.0190)
    p.add_argument("--tol", type=float, default=1e-8)
    p.add_argument("--n-steps", type=int, default=10000)
    p.add_argument("--n-seeds", type=int, default=20)
    p.add_argument("--n-starts", type=int, default=300)
    p.add_argument("--n-gammas", type=int, default=5)
    p.add_argument("--n-max", type=int, default=200000)
    p.add_argument("--log-dist-min", type=float, default=-6.5)
    p.add_argument("--log-dist-max", type=float, default=-4.5)
    p.add_argument(
        "--no-write", dest="write", action="store_false", help="print only (no section in docs/benchmarks.md)"
    )
    args = p.parse_args()
    md = []
    t0 = time.perf_counter()
    cascade_numbers(args.flips, md)
    t1 = time.perf_counter()
    crisis = crisis_numbers(args, md)
    t2 = time.perf_counter()
    lifetime_numbers(crisis, args, md)
    t3 = time.perf_counter()
    print(f"time: cascade {t1 - t0:.1f} s, crisis {t2 - t1:.1f} s, lifetimes {t3 - t2:.1f} s")
    if args.write:
        md.append(f"\nTime: cascade {t1 - t0:.1f} s, crisis {t2 - t1:.1f} s, lifetimes {t3 - t2:.1f} s.\n")
        title = "The crisis numbers: period doublings, boundary crisis, transient lifetimes"
        print("wrote", write_section("crisis", title, "".join(md)))


if __name__ == "__main__":
    main()
