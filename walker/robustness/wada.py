"""The Wada test of a basin picture: is every boundary point of one outcome a boundary point of all?

The grid method of Daza, Wagemakers, Sanjuan and Yorke ("Testing for basins of Wada", Sci. Rep. 5,
16579, 2015). Each point of a labelled grid is the centre of a box, its 3 x 3 neighbourhood; a box is
a boundary box when its nine points carry more than one label. A boundary box that sees fewer than
all ``N_A`` labels is refined: at step ``q`` the segments from the centre to its eight neighbours
carry ``2^q - 1`` equally spaced new points, whose labels the ``compute`` callback gives; the box
sees what its points and all its new points see. ``W_j(q)``: the share of boundary boxes that see
``j`` labels after ``q`` refinement steps. The basins are Wada when ``W_{N_A}`` tends to 1 as ``q``
grows; a boundary between two basins only keeps ``W_2`` near 1 however fine the refinement (the
boxes along it never see the third label). Without ``compute`` only ``q = 0`` (the grid itself) is
available, and the answer is the share at the grid's resolution.

The verdict (:class:`WadaResult`): ``wada`` when ``W_{N_A}(q_max) >= threshold`` (0.95 by default;
Daza et al. stop at ``W_{N_A} > 0.99`` or when it stops growing); the curve ``W_{N_A}(q)`` says how it
changes with resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks

__all__ = ["WadaResult", "wada_test"]

_NEIGHBOURS = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)]


@dataclass(frozen=True)
class WadaResult:
    """The grid method's answer: ``labels`` (the distinct labels, ``N_A = len(labels)``),
    ``n_boundary`` (boundary boxes), ``shares`` (``(q_max + 1, N_A)``: ``W_j(q)`` for ``j = 1..N_A``;
    row ``q``), ``w_all`` (``W_{N_A}(q)``, ``(q_max + 1,)``), ``wada`` (the verdict),
    ``threshold``, ``evaluations`` (labels computed by the refinement)."""

    labels: tuple
    n_boundary: int
    shares: np.ndarray
    w_all: np.ndarray
    wada: bool
    threshold: float
    evaluations: int


def _seen_sets(lab, valid):
    """Per grid point (interior), the bitmask of labels in its 3 x 3 box."""
    ny, nx = lab.shape
    bits = np.where(valid, 1 << lab.astype(np.int64), 0)
    seen = np.zeros((ny - 2, nx - 2), dtype=np.int64)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            seen |= bits[1 + dy : ny - 1 + dy, 1 + dx : nx - 1 + dx]
    return seen


def _popcount(a):
    a = a.copy()
    c = np.zeros_like(a)
    while np.any(a):
        c += a & 1
        a >>= 1
    return c


def wada_test(labels, *, x=None, y=None, compute=None, q_max=4, threshold=0.95, ignore=None):
    """The Wada grid test (module docstring) of the 2-D ``labels`` (integers; ``ignore``: a label
    that is no basin, e.g. ``walker.robustness.OUTCOME_NONE``, skipped).

    ``x``, ``y``: the grid's axes (1-D, the columns' and rows' coordinates) and ``compute``: a
    callable ``compute(points) -> labels`` on ``(m, 2)`` arrays of ``(x, y)`` points, for the
    refinement steps ``q = 1..q_max``; without them only ``q = 0``. Returns :class:`WadaResult`.
    """
    lab = _checks.labels("labels", labels).astype(np.int64)
    if min(lab.shape) < 3:
        raise ValueError(f"labels must be at least 3 x 3, got shape {lab.shape}")
    threshold = _checks.positive("threshold", threshold, 1.0)
    valid = np.ones(lab.shape, dtype=bool) if ignore is None else lab != ignore
    names = tuple(int(v) for v in np.unique(lab[valid]))
    if len(names) < 2:
        raise ValueError("labels must hold at least two basins for a boundary")
    if len(names) > 62:
        raise ValueError("labels must hold at most 62 distinct basins")
    code = np.searchsorted(np.array(names), np.where(valid, lab, names[0]))
    n_a = len(names)
    seen = _seen_sets(code, valid)
    inner_valid = valid[1:-1, 1:-1]
    boundary = (_popcount(seen) > 1) & inner_valid
    by, bx = np.nonzero(boundary)
    seen_b = seen[by, bx]
    full = (1 << n_a) - 1
    if compute is None:
        q_max = 0
    else:
        q_max = _checks.integer("q_max", q_max, 0, 12)
        if x is None or y is None:
            raise ValueError("wada_test's refinement needs the grid's axes x and y")
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.shape != (lab.shape[1],) or y.shape != (lab.shape[0],):
            raise ValueError(f"x and y must be the axes of labels {lab.shape}: got {x.shape}, {y.shape}")
    shares = np.zeros((q_max + 1, n_a))
    evaluations = 0
    for q in range(q_max + 1):
        if q > 0:
            todo = np.nonzero(seen_b != full)[0]
            if todo.size:
                m = 2**q
                ts = np.arange(1, m) / m
                ts = ts[(np.arange(1, m) % 2) == 1]  # the new points of this step (the others: earlier)
                cy, cx = by[todo] + 1, bx[todo] + 1
                pts = []
                for dy, dx in _NEIGHBOURS:
                    ny_ = y[cy + dy]
                    nx_ = x[cx + dx]
                    px = x[cx][:, None] + (nx_ - x[cx])[:, None] * ts[None, :]
                    py = y[cy][:, None] + (ny_ - y[cy])[:, None] * ts[None, :]
                    pts.append(np.stack([px, py], axis=-1))
                pts = np.concatenate(pts, axis=1)  # (boxes, 8 * len(ts), 2)
                new = np.asarray(compute(pts.reshape(-1, 2))).reshape(pts.shape[:2]).astype(np.int64)
                evaluations += new.size
                ok = np.isin(new, names) if ignore is None else (new != ignore) & np.isin(new, names)
                bits = np.where(ok, 1 << np.searchsorted(np.array(names), np.where(ok, new, names[0])), 0)
                seen_b[todo] |= np.bitwise_or.reduce(bits, axis=1)
        counts = _popcount(seen_b)
        for j in range(1, n_a + 1):
            shares[q, j - 1] = float(np.mean(counts == j)) if counts.size else np.nan
    w_all = shares[:, n_a - 1].copy()
    return WadaResult(
        names, int(by.size), shares, w_all, bool(w_all[-1] >= threshold), float(threshold), evaluations
    )
