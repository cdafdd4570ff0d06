"""How much the grid result depends on numerical choices: disagreement rates of ``steps``.

For each gamma, on a uniform grid of the rotated figure window, compares the default integrator with
a much tighter one (order 30, tol 1e-20, dt_scan 0.01), the time limit t_max (30 / 60 / 120), and
early capture on / off: near the stable periodic orbit where there is one (the round ball of
``steps.capture_region=ball`` and the measured ellipses of the default ``ellipse``), else near the samples of
the attractor (``steps.capture_sample_radius``, ``attractor.n_samples`` of the pipeline's defaults,
and 10x that radius: where it starts to go wrong). Prints the fraction of grid points whose step
count (and basin membership) differs. Usage::

    python benchmarks/accuracy.py [--n 256] [--n-max 200] [--gammas 0.011 0.016 0.019]
    python benchmarks/accuracy.py --n 1024 --gammas 0.0187 0.019 0.01903 --only-capture
    python benchmarks/accuracy.py --n 1024 --gammas 0.011 0.016 0.0178 --only-capture

Two further modes compare whole grids point by point, with early capture as the pipeline's steps
stage builds it (``--capture none``: the plain rule):

- ``--kernels``: the lane engine (``kernel="lanes"``, the default) against the single-point kernel
  (``kernel="scalar"``): how many points differ in ``steps``, ``fall``, ``in_basin`` and, bit for bit,
  in the end states; and the two run times::

    python benchmarks/accuracy.py --n 1024 --gammas 0.011 0.016 0.0178 0.019 --kernels

- ``--counting ORDER:TOL ...``: cheaper integrator settings for step counting against
  ``DEFAULT_SETTINGS``: differing points and the time relative to the default (the capture regions
  are built with the default settings, as the attractor stage would)::

    python benchmarks/accuracy.py --n 1024 --gammas 0.011 0.016 0.0178 0.019 \\
        --counting 16:1e-12 14:1e-12 12:1e-10 [--reference]

  (``--reference`` adds each setting's disagreement, the default's included, with the tight
  integrator above.)
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import walker
from walker import IntegratorSettings


def grid(n):
    u = -0.04 + (np.arange(n) + 0.5) * 0.06 / n
    v = 0.2 + (np.arange(n) + 0.5) * 0.8 / n
    uu, vv = np.meshgrid(u, v)
    return walker.from_rotated(uu, vv)


def rate(a, b):
    return float(np.mean(a != b))


def _captured(th, dth, g, n_max, capture, base):
    """count_steps with ``capture``: its result, where its label differs from ``base``, seconds."""
    t0 = time.perf_counter()
    cap = walker.count_steps(th, dth, g, n_max, capture=capture)
    t_cap = time.perf_counter() - t0
    return cap, (cap[0] != base[0]) | (cap[3] != base[3]), t_cap


def pipeline_capture(g, n_max):
    """The capture index the pipeline's steps stage builds at slope ``g`` with its default config
    (attractor stage defaults; measured ellipses at a stable periodic orbit, balls of
    ``steps.capture_sample_radius`` around the samples of another attractor), and its kind."""
    from pipeline.config import AttractorConf, StepsConf

    att = walker.attractor(
        g,
        AttractorConf.n_transient,
        AttractorConf.n_samples,
        AttractorConf.seed,
        max_period=AttractorConf.max_period,
    )
    if att.fell:
        return None, "none (attractor fell)"
    if att.period > 0:
        orb = att.orbit
        if orb is None or not orb.stable:
            return None, "none (unstable orbit)"
        regions = walker.orbit_regions(g, orb.points, orb.points.shape[0])
        return walker.capture_index(
            orb.points, 0.0, True, n_max, regions=regions
        ), f"ellipses, period {att.period}"
    r = StepsConf.capture_sample_radius
    return walker.capture_index(att.points, r, False, n_max), f"{att.points.shape[0]} samples, radius {r:g}"


def _differ(a, b, n_max):
    """Points where two count_steps results differ: steps, fall, in_basin, end states (bitwise)."""
    end = [int(np.sum(x.view(np.uint64) != y.view(np.uint64))) for x, y in ((a[1], b[1]), (a[2], b[2]))]
    return (
        int(np.sum(a[0] != b[0])),
        int(np.sum(a[3] != b[3])),
        int(np.sum((a[0] == n_max) != (b[0] == n_max))),
        *end,
    )


def _timed(fn, *args, **kw):
    # CPU time of the whole process (every numba thread): on a shared machine wall time mostly
    # measures the other processes
    t0 = time.process_time()
    res = fn(*args, **kw)
    return res, time.process_time() - t0


def compare_kernels(th, dth, gammas, n_max, capture):
    print(f"lanes vs single-point kernel, {th.size} points, n_max={n_max}, capture={capture}", flush=True)
    for g in gammas:
        cap, kind = pipeline_capture(g, n_max) if capture == "pipeline" else (None, "none")
        walker.count_steps(th[:64], dth[:64], g, n_max, capture=cap, kernel="scalar")  # compile outside
        scalar, t_s = _timed(walker.count_steps, th, dth, g, n_max, capture=cap, kernel="scalar")
        lanes, t_l = _timed(walker.count_steps, th, dth, g, n_max, capture=cap)
        d = _differ(lanes, scalar, n_max)
        print(
            f"gamma={g} ({kind}): points differing in steps {d[0]}, fall {d[1]}, in_basin {d[2]}, "
            f"theta1_end {d[3]}, dtheta1_end {d[4]} (bitwise); B fraction {np.mean(lanes[0] == n_max):.4f}; "
            f"CPU time single-point {t_s:.1f} s, lanes {t_l:.1f} s ({t_s / t_l:.2f}x)",
            flush=True,
        )


TIGHT = IntegratorSettings(order=30, tol=1e-20, h_max=0.5, dt_scan=0.01)


def compare_counting(th, dth, gammas, n_max, capture, candidates, reference):
    settings = []
    for c in candidates:
        order, tol = c.split(":")
        settings.append(IntegratorSettings(order=int(order), tol=float(tol)))
    print(
        f"counting settings vs DEFAULT_SETTINGS (order {walker.DEFAULT_SETTINGS.order}, tol "
        f"{walker.DEFAULT_SETTINGS.tol:g}), {th.size} points, n_max={n_max}, capture={capture}"
        + (
            ", and vs the tight reference (order 30, tol 1e-20, h_max 0.5, dt_scan 0.01)" if reference else ""
        ),
        flush=True,
    )
    for g in gammas:
        cap, kind = pipeline_capture(g, n_max) if capture == "pipeline" else (None, "none")
        base, t_b = _timed(walker.count_steps, th, dth, g, n_max, capture=cap)
        ref = walker.count_steps(th, dth, g, n_max, capture=cap, settings=TIGHT) if reference else None
        line = f"gamma={g} ({kind}): default {t_b:.1f} s CPU, B fraction {np.mean(base[0] == n_max):.4f}"
        if reference:
            d = _differ(base, ref, n_max)
            line += f"; default vs tight: differing steps {d[0]}, fall {d[1]}, in_basin {d[2]}"
        print(line, flush=True)
        for s in settings:
            walker.count_steps(th[:64], dth[:64], g, n_max, capture=cap, settings=s)
            res, t_s = _timed(walker.count_steps, th, dth, g, n_max, capture=cap, settings=s)
            d = _differ(res, base, n_max)
            line = (
                f"  order {s.order:2d} tol {s.tol:.0e}: differing steps {d[0]}, fall {d[1]}, "
                f"in_basin {d[2]}; CPU time {t_s:.1f} s ({t_b / t_s:.2f}x the default's speed)"
            )
            if reference:
                d = _differ(res, ref, n_max)
                line += f"; vs tight: steps {d[0]}, fall {d[1]}, in_basin {d[2]}"
            print(line, flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--n-max", type=int, default=200)
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.011, 0.016, 0.019])
    ap.add_argument("--only-capture", action="store_true", help="skip the integrator and t_max rows")
    ap.add_argument("--kernels", action="store_true", help="lanes vs single-point kernel, point by point")
    ap.add_argument("--counting", nargs="+", metavar="ORDER:TOL", help="counting settings vs the default")
    ap.add_argument("--capture", choices=["pipeline", "none"], default="pipeline")
    ap.add_argument(
        "--reference", action="store_true", help="--counting: also compare with a tight reference"
    )
    args = ap.parse_args()
    if args.kernels or args.counting:
        th, dth = grid(args.n)
        if args.kernels:
            compare_kernels(th, dth, args.gammas, args.n_max, args.capture)
        if args.counting:
            compare_counting(th, dth, args.gammas, args.n_max, args.capture, args.counting, args.reference)
        return
    from pipeline.config import AttractorConf, StepsConf

    n_samples, r_samples = AttractorConf.n_samples, StepsConf.capture_sample_radius
    th, dth = grid(args.n)
    tight = IntegratorSettings(order=30, tol=1e-20, h_max=0.5, dt_scan=0.01)
    print(f"grid {args.n}x{args.n} rotated window, n_max={args.n_max}")
    for g in args.gammas:
        t0 = time.perf_counter()
        base = walker.count_steps(th, dth, g, args.n_max)
        t_base = time.perf_counter() - t0
        line = [f"gamma={g}: B fraction {np.mean(base[0] == args.n_max):.4f} ({t_base:.1f} s)"]
        for tm in () if args.only_capture else (30.0, 120.0):
            r = walker.count_steps(th, dth, g, args.n_max, t_max=tm)
            line.append(
                f"t_max {tm:g} vs 60: steps differ {rate(base[0], r[0]):.2e} "
                f"(timeouts {np.sum(r[3] == walker.FALL_TIMEOUT)} vs "
                f"{np.sum(base[3] == walker.FALL_TIMEOUT)})"
            )
        if not args.only_capture:
            ref = walker.count_steps(th, dth, g, args.n_max, settings=tight)
            line.append(
                f"default vs tight: steps differ {rate(base[0], ref[0]):.2e}, "
                f"B differs {rate(base[0] == args.n_max, ref[0] == args.n_max):.2e}"
            )
        try:
            orb = walker.periodic_orbit(g) if g < 0.0150 else None
        except ValueError:
            orb = None
        att = walker.attractor(g, 500, 200, seed=0)
        if att.orbit is not None and att.orbit.stable:
            orb = att.orbit
        if orb is not None and orb.stable:
            m = base[0] == args.n_max
            regions = walker.orbit_regions(g, orb.points, orb.period)
            ball = walker.capture_radius(orb.jacobian)
            for name, cap_arg in (
                (f"ball radius {ball:.2e}", (orb.points, ball)),
                (
                    f"ellipses (steps.capture_region=ellipse) radii {np.min(regions.radii):.1e}-"
                    f"{np.max(regions.radii):.1e}, horizon {regions.horizon}",
                    walker.capture_index(orb.points, 0.0, True, args.n_max, regions=regions),
                ),
            ):
                cap, wrong, t_cap = _captured(th, dth, g, args.n_max, cap_arg, base)
                line.append(
                    f"capture (period {orb.period}, {name}): steps differ {wrong.mean():.2e} "
                    f"({int(wrong.sum())} points), end state max diff "
                    f"{np.max(np.abs(base[1][m] - cap[1][m])) if m.any() else 0:.1e}, "
                    f"{t_base / t_cap:.2f}x faster"
                )
        else:
            att = walker.attractor(g, 2000, n_samples, seed=0)
            for r in (r_samples, 10 * r_samples):
                cap, wrong, t_cap = _captured(th, dth, g, args.n_max, (att.points, r, False), base)
                line.append(
                    f"capture at {att.points.shape[0]} samples of the attractor (period {att.period}, "
                    f"lyapunov {att.lyapunov:.3f}), radius {r:.0e}: steps differ {wrong.mean():.2e} "
                    f"({int(wrong.sum())} points, {int(np.sum(wrong & (cap[0] == args.n_max)))} counted "
                    f"as walking that fell), {t_base / t_cap:.2f}x faster"
                )
        print("\n  ".join(line), flush=True)


if __name__ == "__main__":
    main()
