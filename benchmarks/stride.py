"""Throughput of the stride map: walker's Taylor kernel against scipy's solve_ivp, and threads.

Usage: ``python benchmarks/stride.py [--points 2000] [--scipy-points 100] [--scipy-rtol 1e-10] [--n-max 50]``

On the same random points of the rotated figure window (u in [-0.04, 0.02], v in [0.2, 1]) at
gamma = 0.011 it prints:

- walker strides per second on one core (``walker.stride`` is a serial loop; compile excluded by a
  warm-up call), over the points that need integration (not decided at t = 0) and over all points,
  and microseconds per full stride (points that take a step);
- scipy ``solve_ivp`` (DOP853, rtol = atol = 1e-10 by default, events) on a subset of the integrating
  points, scaled per stride; the ratio; and the disagreement with walker on that subset (max
  |difference| on S and on the step time, number of fall-classification mismatches);
- ``count_steps`` (n_max = 50) on 1 and on 2 numba threads, on ``--thread-points`` (20 000) points of
  their own, and the speedup.

Targets (from the issue): >= 300x scipy per core at 1e-9 agreement; <= 10 us per full stride;
2 cores >= 1.8x one core. Times are the best of a few repeats; on a shared machine they are noisy.
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

import walker
from walker import FALL_BACKWARD, FALL_CONTACT_AWAY, FALL_HIP_GROUND, FALL_INVALID, FALL_NONE, FALL_TIMEOUT

GAMMA = 0.011
T_MAX = 60.0


def _best(fn, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _rhs(t, s, gamma):
    th1, d1, th2, d2 = s
    dd1 = math.sin(th1 - gamma)
    return [d1, dd1, d2, dd1 + (d1 * d1 - math.cos(th1 - gamma)) * math.sin(th2)]


def _ev_mid(t, s, gamma):
    return s[0]


def _ev_turn(t, s, gamma):
    return s[1]


def _ev_contact(t, s, gamma):
    return 2.0 * s[0] - s[2]


def _ev_hip(t, s, gamma):
    return s[0] + 0.5 * math.pi


_ev_mid.terminal, _ev_mid.direction = True, -1
_ev_turn.terminal, _ev_turn.direction = True, 1
_ev_contact.terminal, _ev_contact.direction = True, -1
_ev_hip.terminal, _ev_hip.direction = True, -1


def scipy_stride(theta1, dtheta1, gamma, rtol=1e-10):
    """S with solve_ivp as one would write it: phase 1 to theta1 = 0 (no heelstrike is admissible
    before), phase 2 with terminal events for the heelstrike and the hip reaching the ground."""
    if theta1 <= 0.0:
        return math.nan, math.nan, 0.0, FALL_INVALID
    if walker.integrate.falls_backward(theta1, dtheta1, gamma):
        return math.nan, math.nan, 0.0, FALL_BACKWARD
    s0 = [theta1, dtheta1, 2.0 * theta1, (1.0 - math.cos(2.0 * theta1)) * dtheta1]
    kw = dict(method="DOP853", rtol=rtol, atol=rtol, args=(gamma,))
    r1 = solve_ivp(_rhs, (0.0, T_MAX), s0, events=[_ev_mid, _ev_turn], **kw)
    if r1.t_events[1].size:
        return math.nan, math.nan, float(r1.t_events[1][0]), FALL_BACKWARD
    if not r1.t_events[0].size:
        return math.nan, math.nan, T_MAX, FALL_TIMEOUT
    t1 = float(r1.t_events[0][0])
    r2 = solve_ivp(_rhs, (t1, T_MAX), r1.y_events[0][0], events=[_ev_contact, _ev_hip], **kw)
    if r2.t_events[0].size:
        s = r2.y_events[0][0]
        c = math.cos(2.0 * s[0])
        return -s[0], c * s[1], float(r2.t_events[0][0]), FALL_NONE
    if r2.t_events[1].size:
        # whether the foot touched the slope moving away is not tracked here: count it as one code
        return math.nan, math.nan, float(r2.t_events[1][0]), FALL_HIP_GROUND
    return math.nan, math.nan, T_MAX, FALL_TIMEOUT


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", type=int, default=2000)
    p.add_argument("--scipy-points", type=int, default=100)
    p.add_argument(
        "--thread-points", type=int, default=20000, help="points of the 1- vs 2-thread count_steps timing"
    )
    p.add_argument("--n-max", type=int, default=50)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--scipy-rtol", type=float, default=1e-10)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)

    rng = np.random.default_rng(a.seed)
    th, dth = walker.from_rotated(rng.uniform(-0.04, 0.02, a.points), rng.uniform(0.2, 1.0, a.points))
    print(f"{a.points} random points of the rotated window, gamma = {GAMMA}; numba {numba.__version__}")

    # Warm-up: compile (or load from the cache) every kernel used below.
    walker.stride(th[:4], dth[:4], GAMMA)
    walker.count_steps(th[:4], dth[:4], GAMMA, 2)

    _, _, t_all, f_all = walker.stride(th, dth, GAMMA)
    integ = f_all != FALL_BACKWARD  # the rest is decided at t = 0 from the stance energy
    stepped = f_all == FALL_NONE
    counts = {c: int((f_all == c).sum()) for c in sorted(walker.FALL_CAUSES)}
    print(f"fall codes: {counts}; needing integration: {integ.sum()}, stepping: {stepped.sum()}")

    ti, dti = th[integ], dth[integ]
    ts, dts = th[stepped], dth[stepped]
    t_w_all = _best(lambda: walker.stride(th, dth, GAMMA), a.repeats)
    t_w_int = _best(lambda: walker.stride(ti, dti, GAMMA), a.repeats)
    t_w_step = _best(lambda: walker.stride(ts, dts, GAMMA), a.repeats)
    rate_int = ti.size / t_w_int
    print("\nwalker (1 thread, walker.stride):")
    print(f"  integrating points: {rate_int:12.0f} strides/s  ({1e6 / rate_int:.2f} us per stride)")
    print(f"  all points        : {th.size / t_w_all:12.0f} strides/s  (incl. t = 0 decisions)")
    print(
        f"  full strides      : {1e6 * t_w_step / ts.size:.2f} us per full stride "
        f"(mean step time {t_all[stepped].mean():.2f}); target <= 10 us"
    )

    # scipy on a subset of the integrating points, scaled to strides per second.
    m = min(a.scipy_points, ti.size)
    sub = np.linspace(0, ti.size - 1, m).astype(int)
    t0 = time.perf_counter()
    sp = np.array([scipy_stride(float(ti[i]), float(dti[i]), GAMMA, a.scipy_rtol) for i in sub])
    t_sp = time.perf_counter() - t0
    rate_sp = m / t_sp
    k1, k2, kt, kf = walker.stride(ti[sub], dti[sub], GAMMA)
    sf = sp[:, 3].astype(int)
    # scipy does not separate FALL_CONTACT_AWAY from FALL_HIP_GROUND (see scipy_stride)
    kf_cmp = np.where(kf == FALL_CONTACT_AWAY, FALL_HIP_GROUND, kf)
    both = (kf == FALL_NONE) & (sf == FALL_NONE)
    ds = max(np.abs(k1[both] - sp[both, 0]).max(initial=0.0), np.abs(k2[both] - sp[both, 1]).max(initial=0.0))
    dt = np.abs(kt - sp[:, 2]).max()
    print(
        f"\nscipy solve_ivp (DOP853, rtol = atol = {a.scipy_rtol:g}, events), {m} integrating points, scaled:"
    )
    print(f"  {rate_sp:12.1f} strides/s  ({1e6 / rate_sp:.0f} us per stride)")
    print(f"  walker / scipy per core: {rate_int / rate_sp:.0f}x  (target >= 300x)")
    print(
        f"  disagreement on those {m}: max |dS| = {ds:.1e}, max |d step time| = {dt:.1e}, "
        f"classification mismatches = {int((kf_cmp != sf).sum())}"
    )

    # count_steps on 1 and 2 threads, on its own larger draw: on 2000 points a run lasts 0.02 s and
    # the ratio swung between 1.2x and 1.8x from run to run (thread start-up, uneven halves).
    th, dth = walker.from_rotated(
        rng.uniform(-0.04, 0.02, a.thread_points), rng.uniform(0.2, 1.0, a.thread_points)
    )
    nthreads = numba.get_num_threads()
    res = {}
    # Alternate 1 and 2 threads in each repeat, so that load from other processes hits both alike.
    for _ in range(a.repeats):
        for n in (1, 2):
            if n > numba.config.NUMBA_NUM_THREADS:
                continue
            numba.set_num_threads(n)
            t0 = time.perf_counter()
            walker.count_steps(th, dth, GAMMA, a.n_max)
            res[n] = min(res.get(n, math.inf), time.perf_counter() - t0)
    numba.set_num_threads(nthreads)
    steps, _, _, cfall = walker.count_steps(th, dth, GAMMA, a.n_max)
    # strides integrated: every step taken plus each failing step not decided at t = 0
    total = int(steps.sum()) + int(((cfall != FALL_NONE) & (cfall != FALL_BACKWARD)).sum())
    walked = int((steps == a.n_max).sum())
    print(f"\ncount_steps (n_max = {a.n_max}, {total} strides integrated, {walked} walked all):")
    for n, t in res.items():
        print(f"  {n} thread(s): {t:.3f} s  ({total / t:.0f} strides/s)")
    if 1 in res and 2 in res:
        print(f"  speedup 2 threads / 1 thread: {res[1] / res[2]:.2f}x  (target >= 1.8x)")
    print("\n(times are the best of a few repeats on a shared machine: noisy)")


if __name__ == "__main__":
    main()
