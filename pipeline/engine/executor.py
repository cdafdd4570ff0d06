"""Running a list of dask tasks: local threads (cores + 1) or an existing dask.distributed cluster.

One level of parallelism: each task runs a serial, GIL-releasing numba kernel
(``walker.count_steps_serial``), and the threads (or the cluster's workers) run tasks side by side.
Locally there is one thread more than cores: while a task writes its tile (waiting on zarr's I/O
thread) the others keep every core computing (``benchmarks/grid.py --threads`` measures it).
A progress bar shows on stages that take longer than a second when the output is a terminal
(``progress=None``); a log or a batch job gets the stage lines alone.
"""

from __future__ import annotations

import os
import sys

__all__ = ["Executor", "ClusterError"]


class ClusterError(RuntimeError):
    """The dask cluster failed the run (scheduler lost, a worker killed too often, no answer): one
    line for the user. Tiles already written are kept; a rerun resumes."""


class Executor:
    """Runs ``dask.delayed`` tasks. ``address``: "" = in-process threads, else ``tcp://host:port``.

    Construction touches nothing; the distributed client is opened on first use and closed by
    :meth:`close`.
    """

    def __init__(self, address: str = "", num_workers: int = 0, progress: bool | None = None):
        self.address = address
        self.num_workers = num_workers or (os.cpu_count() or 1) + 1
        self.progress = sys.stdout.isatty() if progress is None else progress
        self._client = None

    @property
    def kind(self) -> str:
        return f"distributed {self.address}" if self.address else f"threads x{self.num_workers}"

    def _get_client(self):
        if self._client is None:
            from distributed import Client

            self._client = Client(self.address, timeout="10s")
        return self._client

    def run(self, tasks: list) -> list:
        """Compute ``tasks`` (dask.delayed); returns their results in order."""
        if not tasks:
            return []
        if self.address:
            return self._run_distributed(tasks)
        import dask
        import dask.threaded
        from dask.diagnostics import ProgressBar

        # The threaded scheduler as a function: named by a string, dask imports dask.distributed on
        # every process's first compute only to look for an active client.
        kw = {"scheduler": dask.threaded.get, "num_workers": self.num_workers}
        if self.progress:
            with ProgressBar(minimum=1.0, dt=0.5):
                return list(dask.compute(*tasks, **kw))
        return list(dask.compute(*tasks, **kw))

    def _run_distributed(self, tasks: list) -> list:
        from concurrent.futures import CancelledError

        from distributed import KilledWorker, progress
        from distributed.comm.core import CommClosedError

        try:
            client = self._get_client()
            futures = client.compute(tasks)
            if self.progress:
                progress(futures)
            return client.gather(futures)
        except (CancelledError, CommClosedError, KilledWorker, TimeoutError) as exc:
            # the cluster's failure, not the tiles': errors raised inside a tile come through gather
            # as themselves (a worker's full disk stays a storage error)
            first = (str(exc).strip().splitlines() or [""])[0]
            raise ClusterError(
                f"cluster error: the dask cluster at {self.address} failed the run ({type(exc).__name__}: "
                f"{first}); finished tiles are kept: rerun the same command to resume"
            ) from None

    def close(self) -> None:
        if self._client is not None:
            client, self._client = self._client, None
            try:
                client.close(timeout=5)
            except Exception:  # a lost scheduler: closing is best effort, the error is reported already
                pass
