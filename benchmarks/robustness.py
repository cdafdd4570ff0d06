"""Cost and values of the four robustness quantifiers per slope, the paper's model.

Usage: ``python benchmarks/robustness.py [--gammas 0.009 0.011 0.013 0.016] [--n-max 200]
[--threads 2] [--grid 128] [--q-max 3] [--no-write]``

Per slope, each timed alone (wall clock, numba on ``--threads`` threads, after one warm-up call of
every quantifier so no compilation is timed), from the attractor's period points (the stable period-1
gait while it is stable; at 0.016 the stable period-2 gait, ``walker.attractor(...).points[:p]``):

- the minimal fatal perturbation (``walker.robustness.minimal_fatal_perturbation``; resolution 1e-4,
  64 directions, the worst of the period points);
- the fatal push at 10 phases 0.05, 0.15, ..., 0.95 of the step (``fatal_push``; resolution 1e-4),
  forward and backward (the smallest over the phases, and the phase);
- the gait sensitivity norm (``gait_sensitivity_norm``, 60 steps, with its simulated check);
- local basin stability at r = 0.005 and 0.01, 1000 Monte Carlo samples each (``local_basin_stability``);
- the Wada test of the three outcomes (walks / falls forward / falls backward, ``outcome_labels``) on a
  ``--grid`` x ``--grid`` grid of the rotated window of the paper's figures (``walker.paper.
  ROTATED_WINDOW``), refined to ``--q-max`` by walking the new points (``count_steps`` with the same
  ``n_max``).

It prints, and writes to ``docs/benchmarks.md`` (its section between the ``robustness`` markers, with
date, machine and command), the values and the seconds of each. Goal: under a minute per slope.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numba
import numpy as np
from _report import markdown_table, write_section

import walker
from walker.frames import from_frame
from walker.robustness import (
    OUTCOME_NONE,
    fatal_push,
    gait_sensitivity_norm,
    local_basin_stability,
    minimal_fatal_perturbation,
    outcome_labels,
    wada_test,
)

PHASES = np.arange(10) / 10 + 0.05
RADII = (0.005, 0.01)


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def _outcomes(gamma, n_max):
    def compute(uv):
        th, dth = from_frame(uv[:, 0], uv[:, 1], "rotated")
        steps, _, _, fall = walker.count_steps(
            np.ascontiguousarray(th), np.ascontiguousarray(dth), gamma, n_max
        )
        return outcome_labels(steps, fall, n_max)

    return compute


def wada(gamma, n_max, n, q_max):
    """The Wada test of the three outcomes on an ``n x n`` grid of the rotated window."""
    window = walker.paper.ROTATED_WINDOW
    u, v = walker.grid.axes(*window, (n, n))
    uu, vv = np.meshgrid(u, v)
    compute = _outcomes(gamma, n_max)
    labels = compute(np.stack([uu.ravel(), vv.ravel()], axis=-1)).reshape(n, n)
    return wada_test(labels, x=u, y=v, compute=compute, q_max=q_max, ignore=OUTCOME_NONE)


def gait(gamma):
    """The attractor's period and period points (from the period-1 gait perturbed by 1e-6)."""
    a = walker.attractor(gamma, 2000, 256, seed=0)
    if a.fell or a.period == 0 or a.orbit is None or not a.orbit.stable:
        raise SystemExit(f"no stable periodic attractor at gamma = {gamma}")
    return a.period, a.orbit.points[: a.period]


def quantifiers(gamma, a):
    p, pts = gait(gamma)
    point = None if p == 1 else pts
    z = None if p == 1 else pts[0]
    fns = {
        "mfp": lambda: minimal_fatal_perturbation(gamma, n_max=a.n_max, point=point, resolution=1e-4),
        "push": lambda: fatal_push(gamma, PHASES, n_max=a.n_max, point=z, resolution=1e-4),
        "gsn": lambda: gait_sensitivity_norm(gamma, point=z, period=p),
        "lbs": lambda: local_basin_stability(gamma, RADII, n_samples=1000, n_max=a.n_max, point=z),
        "wada": lambda: wada(gamma, a.n_max, a.grid, a.q_max),
    }
    out = {}
    for name, fn in fns.items():
        out[name] = _timed(fn)
    return p, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gammas", type=float, nargs="+", default=[0.009, 0.011, 0.013, 0.016])
    ap.add_argument("--n-max", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--grid", type=int, default=128)
    ap.add_argument("--q-max", type=int, default=3)
    ap.add_argument("--no-write", action="store_true", help="print only; leave docs/benchmarks.md alone")
    a = ap.parse_args(argv)
    numba.set_num_threads(min(a.threads, numba.config.NUMBA_NUM_THREADS))

    # warm-up: every kernel compiled (or loaded from the cache) before anything is timed
    minimal_fatal_perturbation(0.011, n_max=5, resolution=1e-3, n_directions=4)
    fatal_push(0.011, [0.5], n_max=5, resolution=1e-2)
    gait_sensitivity_norm(0.011, n_steps=2)
    local_basin_stability(0.011, [0.01], n_samples=8, n_max=5)
    wada(0.011, 5, 8, 1)

    rows, vals = [], []
    for g in a.gammas:
        p, r = quantifiers(g, a)
        (mfp, t_mfp), (push, t_push), (gsn, t_gsn) = r["mfp"], r["push"], r["gsn"]
        (lbs, t_lbs), (wd, t_wada) = r["lbs"], r["wada"]
        total = t_mfp + t_push + t_gsn + t_lbs + t_wada
        kf, kb = int(np.argmin(push.forward)), int(np.argmin(push.backward))
        ang = math.degrees(math.atan2(mfp.direction[1], mfp.direction[0]))
        rows.append(
            (
                g,
                p,
                f"{t_mfp:.1f}",
                f"{t_push:.1f}",
                f"{t_gsn:.2f}",
                f"{t_lbs:.1f}",
                f"{t_wada:.1f}",
                f"{total:.1f}",
            )
        )
        w = ", ".join(f"{x:.3f}" for x in wd.w_all)
        vals.append(
            (
                g,
                p,
                f"{mfp.radius:.4f} at {ang:.0f} deg" + (f" (mean {mfp.mean_radius:.4f})" if p > 1 else ""),
                f"{push.forward[kf]:.4f} at {PHASES[kf]:.2f}",
                f"{push.backward[kb]:.4f} at {PHASES[kb]:.2f}",
                f"{gsn.norm:.2f} ({gsn.fd_norm:.2f})",
                " / ".join(f"{x:.2f} +- {e:.2f}" for x, e in zip(lbs.probability, lbs.error, strict=True)),
                f"{wd.n_boundary}",
                w,
                "yes" if wd.wada else "no",
            )
        )
        print(
            f"gamma {g}: period {p}; MFP {vals[-1][2]} ({t_mfp:.1f} s); push fwd {vals[-1][3]}, "
            f"bwd {vals[-1][4]} ({t_push:.1f} s); GSN {vals[-1][5]} ({t_gsn:.2f} s); LBS {vals[-1][6]} "
            f"({t_lbs:.1f} s); Wada W3 {w}, {wd.evaluations} evaluations ({t_wada:.1f} s); "
            f"total {total:.1f} s"
        )
        print("  fatal push forward per phase ", np.round(push.forward, 4))
        print("  fatal push backward per phase", np.round(push.backward, 4))
    if not a.no_write:
        timing = markdown_table(
            ("gamma", "period", "MFP s", "fatal push s", "GSN s", "LBS s", "Wada s", "total s"), rows
        )
        values = markdown_table(
            (
                "gamma",
                "period",
                "MFP radius (direction)",
                "fatal push forward (phase)",
                "fatal push backward (phase)",
                "GSN (simulated)",
                f"LBS r = {RADII[0]} / {RADII[1]}",
                "boundary boxes",
                "W_3(q), q = 0..",
                "Wada",
            ),
            vals,
        )
        body = (
            f"Paper model, n_max = {a.n_max}; numba on {numba.get_num_threads()} threads; wall-clock seconds "
            "of each quantifier alone, after a warm-up (no compilation timed). From the attractor's period "
            "points (the period-1 gait, at 0.016 the period-2 gait: MFP the worst of its two points, the "
            "others from its first). MFP: resolution 1e-4, scan step 8e-4, 64 directions (angle from the "
            "theta1 axis in (theta1, theta1')); fatal push: the smallest |Delta theta1'| over 10 phases "
            "0.05..0.95 of the step, resolution 1e-4; GSN: 60 steps, in brackets its simulated check; "
            "LBS: 1000 samples per radius (+- its standard error); Wada: the three outcomes on a "
            f"{a.grid} x {a.grid} grid of the rotated window {walker.paper.ROTATED_WINDOW}, refined to "
            f"q = {a.q_max} (Wada: W_3(q_max) >= 0.95; W_3 still grows with q, so a no at this q_max is the "
            "resolution's answer, not the basins'). Goal: under a minute per slope. Load average at the end "
            f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} (a shared machine).\n\n"
            + timing
            + "\n\n"
            + values
        )
        print(
            "wrote", write_section("robustness", "Robustness quantifiers (`benchmarks/robustness.py`)", body)
        )


if __name__ == "__main__":
    main()
