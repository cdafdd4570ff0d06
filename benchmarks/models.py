"""Cost of a stride per model: the controlled walker against the paper's model, lanes and scalar kernels.

Usage: ``python benchmarks/models.py [--points 400] [--n-max 50] [--repeats 5] [--gamma 0.011]
[--no-write]``

Each model walks from ``--points`` starts around its own stable period-1 gait (``walker.feedback.
find_gait``; uniform in a box of +-0.01 rad and +-0.01 rad per sqrt(l/g), kept where they take
``n_max`` steps), so every stride timed is a full step: ``count_steps_serial`` (one core, no capture)
with the lane engine (``kernel="lanes"``) and the single-point kernel (``kernel="scalar"``), all
models and kernels timed side by side (interleaved, best of ``--repeats``, the thread's CPU time).
The models: the paper's (``model=None``), ``controlled()`` with every parameter 0 on the paper model's
own starts (the price of the extra terms alone: the same strides), ``controlled(k=1, P=0.02)`` and
``controlled(k=1, P=0.02, kappa=2)``. It prints, and writes to ``docs/benchmarks.md`` (its section
between the ``models`` markers, with date, machine and command), microseconds per stride, the mean
step time of those strides (a gait with longer steps costs more integrator steps per stride), and
the ratio to the paper model per stride and per unit of walking time (goal: within 10 %).
"""

from __future__ import annotations

import argparse
import os

import numba
import numpy as np
from _report import markdown_table, write_section
from _timing import interleaved

import walker
from walker.feedback import find_gait
from walker.models import controlled


def _walking_starts(model, gamma, n, n_max, rng):
    """Up to ``n`` starts around the model's gait that take ``n_max`` steps, and their mean step
    time (from one orbit of ``n_max`` strides per start)."""
    mp = (model or controlled()).without_feedback().kernel_params()
    z = find_gait(gamma, mp)
    if z is None:
        raise SystemExit(f"no period-1 gait for {model} at gamma = {gamma}")
    th = z[0] + rng.uniform(-0.01, 0.01, 2 * n)
    dth = z[1] + rng.uniform(-0.01, 0.01, 2 * n)
    steps = walker.count_steps_serial(th, dth, gamma, n_max, model=model)[0]
    keep = np.nonzero(steps == n_max)[0][:n]
    th, dth = th[keep], dth[keep]
    # the mean step time over the strides counted: a step from each point of the orbits
    t, x, y = 0.0, th.copy(), dth.copy()
    for _ in range(n_max):
        x, y, dt, _ = walker.stride(x, y, gamma, model=model)
        t += float(np.sum(dt))
    return th, dth, t / (th.size * n_max)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", type=int, default=400)
    p.add_argument("--n-max", type=int, default=50)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--gamma", type=float, default=0.011)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-write", action="store_true", help="print only; leave docs/benchmarks.md alone")
    a = p.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    g = a.gamma

    models = {
        "paper (model=None)": None,
        "controlled(), every parameter 0": controlled(),
        "controlled(k=1, P=0.02)": controlled(hip_stiffness=1.0, push_off=0.02),
        "controlled(k=1, P=0.02, kappa=2)": controlled(hip_stiffness=1.0, push_off=0.02, push_off_gain=2.0),
    }
    starts = {}
    for name, m in models.items():
        if name.startswith("controlled(), "):
            starts[name] = starts["paper (model=None)"]  # the same strides as the paper model's
            continue
        starts[name] = _walking_starts(m, g, a.points, a.n_max, rng)
    fns = {}
    for name, m in models.items():
        th, dth, _ = starts[name]
        for kernel in ("lanes", "scalar"):
            walker.count_steps_serial(th[:4], dth[:4], g, 2, kernel=kernel, model=m)  # compile or load
            fns[(name, kernel)] = lambda th=th, dth=dth, kernel=kernel, m=m: walker.count_steps_serial(
                th, dth, g, a.n_max, kernel=kernel, model=m
            )
    best = interleaved(fns, a.repeats)

    print(f"gamma = {g}, n_max = {a.n_max}, numba {numba.__version__}; count_steps_serial, 1 thread")
    rows = []
    ref = {}
    for name in models:
        th, _, t_step = starts[name]
        for kernel in ("lanes", "scalar"):
            us = 1e6 * best[(name, kernel)] / (th.size * a.n_max)
            per_t = us / t_step
            if name.startswith("paper"):
                ref[kernel] = (us, per_t)
            r_s, r_t = us / ref[kernel][0], per_t / ref[kernel][1]
            rows.append(
                (name, kernel, th.size * a.n_max, f"{t_step:.3f}", f"{us:.2f}", f"{r_s:.2f}", f"{r_t:.2f}")
            )
            print(
                f"  {name:34s} {kernel:6s} {us:6.2f} us/stride  step time {t_step:.3f}  "
                f"x paper: {r_s:.2f} per stride, {r_t:.2f} per unit time"
            )
    if not a.no_write:
        header = (
            "model",
            "kernel",
            "full strides",
            "mean step time",
            "us per stride",
            "/ paper, per stride",
            "/ paper, per unit time",
        )
        body = (
            f"gamma = {g}, n_max = {a.n_max}; starts around each model's own gait (the all-zero "
            "controlled model on the paper model's starts: the same strides); count_steps_serial, one "
            f"thread, best of {a.repeats} interleaved repeats of the thread's CPU time; numpy "
            f"{np.__version__}; load average at the end {', '.join(f'{x:.1f}' for x in os.getloadavg())} "
            "(a shared machine). Goal: the controlled walker within 10 % of the paper model.\n\n"
            + markdown_table(header, rows)
        )
        print("wrote", write_section("models", "Models (`benchmarks/models.py`)", body))


if __name__ == "__main__":
    main()
