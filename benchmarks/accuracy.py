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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=256)
    ap.add_argument("--n-max", type=int, default=200)
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.011, 0.016, 0.019])
    ap.add_argument("--only-capture", action="store_true", help="skip the integrator and t_max rows")
    args = ap.parse_args()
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
