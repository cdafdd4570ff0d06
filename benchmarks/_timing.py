"""Timing shared by the benchmarks: the best CPU time of interleaved repeats."""

from __future__ import annotations

import math
import time

__all__ = ["interleaved"]


def interleaved(fns, repeats):
    """Best CPU time of the calling thread for each of ``fns`` (name -> callable: single-threaded
    work), calling them in turn ``repeats`` times. CPU time, not wall time: on a shared machine the
    time a process waits for a core is not the kernel's."""
    best = dict.fromkeys(fns, math.inf)
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.thread_time()
            fn()
            best[name] = min(best[name], time.thread_time() - t0)
    return best
