"""Ranges that walker's functions check and the config layer checks too, in one place that imports
nothing heavy (the config layer must start without numba or scipy).

- ``CELLS_MIN``, ``CELLS_MAX``: cells per axis of the rough-terrain Markov chain
  (:func:`walker.terrain.terrain_chain`); below ``CELLS_MIN`` the chain cannot resolve B (one cell
  gives a mean of 0.004 steps where 8 give 5.9).
"""

from __future__ import annotations

__all__ = ["CELLS_MIN", "CELLS_MAX"]

CELLS_MIN = 8
CELLS_MAX = 2048
