"""A stochastic map discretised on cells (Ulam's method), with absorbing fallen and escaped states.

Generic in the dimension ``d`` and in the map, so that the same code is checked on maps with known
exit times (the tests) and used for the walker (:mod:`walker.terrain.chain`).

**The map**: ``step(points, node) -> (next_points, fell)`` on ``(n, d)`` arrays, for one value
``node`` of the noise (for the walker: the slope); the noise has the quadrature ``(nodes, weights)``.

**Cells**: a :class:`CellGrid` is a box ``lo <= z < hi`` of ``shape`` equal cells in the frame
``z = axes (x - origin)`` (``axes`` orthonormal rows). Only the cells reachable from the start
cells are kept (breadth-first closure), so a thin cloud in a large box costs what it covers.

**Transitions**: from cell ``i``, each of the ``m^d`` sub-grid points (cell-centred, spacing
``1 / m`` of the cell) goes through ``step`` at each node; the transition ``i -> j`` gets the
weight ``w_node / m^d`` for each image in cell ``j``. An image of a fall goes to the absorbing
*fallen* state; an image outside the box to the absorbing *escaped* state. ``Q`` (scipy.sparse CSR,
states x states) holds the transitions between cells, so ``Q 1 + p_fall + p_escape = 1``.

**Counting** (the Monte Carlo's): ``mean_steps`` counts the successful strides before the fall,
not the fatal one. A stride into the escaped state succeeded (the walker is outside the mesh, not
down) and counts; the walk then stops being followed, so the mean is short by the escaped walkers'
further lifetimes -- which is why the escape probability is reported beside it::

    m = Q (1 + m) + p_escape   <=>   (I - Q) m = 1 - p_fall
    e = Q e + p_escape         <=>   (I - Q) e = p_escape     (probability of ending by escape)

**Spectrum**: ``lambda2`` is the Perron root of the sub-stochastic ``Q`` (the full chain's second
eigenvalue after the absorbing states' 1); far from the start, ``P(steps >= n) ~ c lambda2^n``.
It is the eigenvalue of largest real part (Perron-Frobenius: ``Q >= 0``), which is what
ARPACK is asked for -- not the largest modulus, which a period-2 attractor can share with
``-lambda2``. The quasi-stationary distribution ``pi`` is its left
eigenvector (``pi Q = lambda2 pi``, ``sum pi = 1``); from ``pi`` the lifetime is exactly geometric
and ``pi m = lambda2 / (1 - lambda2)`` (checked in the tests).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:  # scipy.sparse is imported where it is used: see walker.terrain.slopes
    import scipy.sparse as sp

__all__ = ["CellGrid", "CellChain", "ChainSolution", "build_cell_chain", "solve_chain", "mean_steps_at"]


class CellGrid(NamedTuple):
    """Box of ``shape`` cells, ``lo <= z < hi`` in the frame ``z = axes @ (x - origin)``.

    ``origin`` ``(d,)``, ``axes`` ``(d, d)`` orthonormal rows, ``lo`` / ``hi`` ``(d,)``, in the
    state's units; ``shape``: cells per frame axis.
    """

    origin: np.ndarray
    axes: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    shape: tuple

    @property
    def cell_size(self):
        """Cell edge lengths along the frame axes, ``(d,)``."""
        return (self.hi - self.lo) / np.asarray(self.shape)

    def keys(self, x):
        """Flat cell index of each point of ``x`` ``(n, d)`` (C order over ``shape``); -1 outside."""
        z = (np.asarray(x, dtype=float) - self.origin) @ self.axes.T
        with np.errstate(invalid="ignore"):
            idx = np.floor((z - self.lo) / self.cell_size)
        inside = np.all((idx >= 0) & (idx < np.asarray(self.shape)), axis=1)
        out = np.full(z.shape[0], -1, dtype=np.int64)
        out[inside] = np.ravel_multi_index(tuple(idx[inside].astype(np.int64).T), self.shape)
        return out

    def samples(self, keys, m):
        """The ``m^d`` cell-centred sub-grid points of each cell in ``keys``: ``(len(keys) m^d, d)``,
        the points of one cell consecutive."""
        keys = np.asarray(keys, dtype=np.int64)
        d = len(self.shape)
        idx = np.stack(np.unravel_index(keys, self.shape), axis=1).astype(float)
        frac = (np.arange(m) + 0.5) / m
        sub = np.stack(np.meshgrid(*([frac] * d), indexing="ij"), axis=-1).reshape(-1, d)
        z = self.lo + (idx[:, None, :] + sub[None, :, :]) * self.cell_size
        return z.reshape(-1, d) @ self.axes + self.origin


class CellChain(NamedTuple):
    """The discretised chain (module docstring).

    ``grid``: the :class:`CellGrid`; ``keys`` ``(N,)``: flat cell index of each state, in discovery
    order (the start cells first); ``Q``: CSR ``(N, N)`` transitions between cells; ``p_fall``,
    ``p_escape`` ``(N,)``: probabilities of the absorbing transitions; ``nodes``, ``weights``: the
    noise quadrature; ``m``: sub-grid points per cell edge; ``n_evaluations``: calls of the map on
    single points (strides, for the walker) spent building it.
    """

    grid: CellGrid
    keys: np.ndarray
    Q: sp.csr_matrix
    p_fall: np.ndarray
    p_escape: np.ndarray
    nodes: np.ndarray
    weights: np.ndarray
    m: int
    n_evaluations: int

    def states(self, x):
        """State index of the cell holding each point of ``x`` ``(n, d)``; -1 where none does."""
        return _state_lookup(self.keys)(self.grid.keys(x))


def _state_lookup(keys):
    """``lookup(k)``: the state index of each cell key ``k`` among the chain's ``keys`` (-1 where the
    key is not a state, or negative). Sorts ``keys`` once, for the many lookups of one chain."""
    order = np.argsort(keys)
    ordered = keys[order]

    def lookup(k):
        pos = np.minimum(np.searchsorted(ordered, k), keys.size - 1)
        hit = (k >= 0) & (ordered[pos] == k)
        return np.where(hit, order[pos], -1)

    return lookup


class ChainSolution(NamedTuple):
    """What :func:`solve_chain` derives (module docstring).

    ``mean_steps`` ``(N,)``: expected successful strides before the fall from each cell;
    ``p_escaped`` ``(N,)``: probability the walk leaves the mesh instead of falling; ``lambda2``:
    Perron root of ``Q``; ``relaxation``: ``1 / (1 - lambda2)`` (steps); ``qsd`` ``(N,)``: the
    quasi-stationary distribution; ``qsd_escape``: fraction of the absorption from ``qsd`` that is
    escape, ``pi p_escape / (pi (p_fall + p_escape))``.
    """

    mean_steps: np.ndarray
    p_escaped: np.ndarray
    lambda2: float
    relaxation: float
    qsd: np.ndarray
    qsd_escape: float


def _check_rule(nodes, weights, n_rows):
    nodes = np.atleast_2d(np.asarray(nodes, dtype=float))
    weights = np.asarray(weights, dtype=float)
    if weights.ndim != 1 or nodes.shape[1] != weights.size or abs(weights.sum() - 1.0) > 1e-12:
        raise ValueError("nodes must be (rows, n) and weights (n,), the weights summing to 1")
    if nodes.shape[0] not in (1, n_rows):
        raise ValueError(f"nodes must have 1 row or one per sample point of a cell ({n_rows})")
    if not (np.all(np.isfinite(nodes)) and np.all(weights >= 0)):
        raise ValueError("nodes must be finite and weights >= 0")
    return nodes, weights


def _images(step, pts, nodes, workers):
    """``step`` of the sample points at every node; row ``k`` of ``nodes`` serves the ``k``-th
    sample point of each cell. Returns a list of ``(sample_index, node_index, image, fell)``.
    numba kernels release the GIL, so threads over the nodes run in parallel."""
    rows = nodes.shape[0]
    jobs = [(k, j) for k in range(rows) for j in range(nodes.shape[1])]

    def one(job):
        k, j = job
        x = pts if rows == 1 else pts[k::rows]
        img, fell = step(x, float(nodes[k, j]))
        return k, j, img, np.asarray(fell, dtype=bool)

    if workers <= 1 or len(jobs) == 1:
        return [one(job) for job in jobs]
    with ThreadPoolExecutor(workers) as ex:
        return list(ex.map(one, jobs))


def build_cell_chain(step, grid, starts, nodes, weights, m, *, max_states=2_000_000, batch=2048, workers=1):
    """Discretise ``step`` on the cells of ``grid`` reachable from the points ``starts``.

    **Arguments**: ``step``: the map (module docstring); ``nodes`` ``(rows, n)``, ``weights``
    ``(n,)``: the noise quadrature, one row for every sample point or one row per sample point of a
    cell (:func:`walker.terrain.slopes.normal_quadrature` with ``n_sub = m^d``); ``grid``: a
    :class:`CellGrid`; ``starts`` ``(k, d)``: points whose cells seed the closure (all inside the
    box); ``m``: sample points per cell edge (>= 1); ``max_states``: a closure that grows past it
    raises ``ValueError`` (cells far too fine for the box); ``batch``: cells mapped at a time
    (bounds memory: ``batch m^d n`` images at once); ``workers``: threads over the nodes.

    **Returns** a :class:`CellChain`.
    """
    import scipy.sparse as sp

    if isinstance(m, (bool, np.bool_)) or not isinstance(m, (int, np.integer)) or m < 1:
        raise ValueError(f"m must be an integer >= 1, got {m!r}")
    m_pts = int(m) ** len(grid.shape)
    nodes, weights = _check_rule(nodes, weights, m_pts)
    rows_rule = nodes.shape[0]
    start_keys = grid.keys(np.atleast_2d(starts))
    if np.any(start_keys < 0):
        raise ValueError("every start point must lie inside the grid's box")
    known = list(dict.fromkeys(start_keys.tolist()))  # discovery order, start cells first
    seen = set(known)
    n_box = int(np.prod(grid.shape))
    blocks, fall, esc = [], [], []
    done = 0
    while done < len(known):
        frontier = np.asarray(known[done : done + batch], dtype=np.int64)
        pts = grid.samples(frontier, m)
        cell = np.repeat(np.arange(frontier.size), m_pts)
        f_b, e_b = np.zeros(frontier.size), np.zeros(frontier.size)
        src, dst, val = [], [], []
        for k, j, img, fell in _images(step, pts, nodes, workers):
            at = cell if rows_rule == 1 else cell[k::rows_rule]
            key = grid.keys(img)
            key[fell] = -2
            wp = weights[j] / m_pts
            np.add.at(f_b, at[key == -2], wp)
            np.add.at(e_b, at[key == -1], wp)
            ok = key >= 0
            src.append(at[ok])
            dst.append(key[ok])
            val.append(np.full(int(ok.sum()), wp))
        # Rows of this batch, columns still cell keys (a cell's state index may not exist yet);
        # summing the duplicates now keeps memory at the number of distinct transitions.
        block = sp.csr_matrix(
            (np.concatenate(val), (np.concatenate(src), np.concatenate(dst))), shape=(frontier.size, n_box)
        )
        block.sum_duplicates()
        blocks.append(block)
        for new in np.unique(block.indices).tolist():
            if new not in seen:
                seen.add(new)
                known.append(new)
        if len(known) > max_states:
            raise ValueError(
                f"the chain exceeds max_states={max_states} cells: coarser cells or a smaller box"
            )
        fall.append(f_b)
        esc.append(e_b)
        done += frontier.size
    keys = np.asarray(known, dtype=np.int64)
    n = keys.size
    to_state = np.full(n_box, -1, dtype=np.int64) if n_box <= 1 << 26 else None
    q = sp.vstack(blocks, format="csr")
    if to_state is not None:
        to_state[keys] = np.arange(n)
        cols = to_state[q.indices]
    else:
        order = np.argsort(keys)
        cols = order[np.searchsorted(keys[order], q.indices)]
    q = sp.csr_matrix((q.data, cols, q.indptr), shape=(n, n))
    q.sort_indices()
    n_eval = n * m_pts * weights.size
    return CellChain(grid, keys, q, np.concatenate(fall), np.concatenate(esc), nodes, weights, int(m), n_eval)


DIRECT_MAX = 3000  # up to this many states a sparse LU; beyond, its fill-in grows too fast (GMRES)


def _solver(q, direct_max):
    """``solve(b)`` for ``(I - Q) x = b``: sparse LU for small chains, GMRES for large ones. The
    cells' transitions reach across the noise's spread, so LU fills in badly (130 million entries
    for a 33 000-state chain of the walker, docs/terrain.md); GMRES needs a few dozen iterations
    because ``I - Q`` is an M-matrix with ``||Q|| <= 1`` (its iterations converge like the
    lifetime's decay)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    n = q.shape[0]
    a = sp.identity(n, format="csr") - q
    if n <= direct_max:
        lu = spla.splu(a.tocsc())
        return lu.solve

    def solve(b):
        x, info = spla.gmres(a, b, rtol=1e-13, atol=0.0, restart=200, maxiter=10_000)
        res = np.linalg.norm(a @ x - b)
        if info != 0 or res > 1e-10 * max(np.linalg.norm(b), 1e-300):
            raise RuntimeError(f"GMRES did not converge on the chain (info {info}, residual {res:.2e})")
        return x

    return solve


def _perron(q):
    """Perron root of ``q`` and its left eigenvector (module docstring)."""
    import scipy.sparse.linalg as spla

    n = q.shape[0]
    if n <= 2:
        w, v = np.linalg.eig(q.toarray().T)
        k = int(np.argmax(w.real))
        return float(w[k].real), np.abs(v[:, k].real)
    w, v = spla.eigs(q.T.tocsr(), k=1, which="LR", v0=np.ones(n), tol=1e-14, maxiter=100_000)
    return float(w[0].real), np.abs(v[:, 0].real)


def solve_chain(chain, *, direct_max=DIRECT_MAX):
    """Mean strides to fall, escape probabilities, ``lambda2`` and the quasi-stationary distribution.

    ``direct_max``: largest chain solved by sparse LU (beyond: GMRES). **Returns** a
    :class:`ChainSolution` (module docstring); ``RuntimeError`` if an iterative solve fails to
    converge.
    """
    solve = _solver(chain.Q, direct_max)
    mean = solve(1.0 - chain.p_fall)
    p_esc = solve(chain.p_escape)
    lam, pi = _perron(chain.Q)
    pi = pi / pi.sum()
    out = pi @ (chain.p_fall + chain.p_escape)
    qsd_escape = float(pi @ chain.p_escape / out) if out > 0 else 0.0
    relax = 1.0 / (1.0 - lam) if lam < 1.0 else np.inf
    return ChainSolution(mean, p_esc, lam, relax, pi, qsd_escape)


def mean_steps_at(chain, solution, points, step, nodes, weights):
    """Mean strides to fall from exact ``points`` ``(n, d)``: one exact step, then the cells.

    ``m(x) = sum_j w_j [not fell_j] (1 + m(cell(step(x, node_j))))``, with ``m = 0`` outside the
    chain's cells (the stride counts, the rest is not followed). Starting from a point rather than
    from its cell's average removes the start cell's own discretisation error. ``nodes``
    ``(rows, n)``, ``weights`` ``(n,)``: the quadrature of that first step, all rows together (the
    rows of :func:`walker.terrain.slopes.normal_quadrature` are one finer rule). **Returns**
    ``(mean_steps, p_unmeshed)``: the estimate and, per point, the probability that the first image
    lies outside the chain's cells.
    """
    x = np.atleast_2d(np.asarray(points, dtype=float))
    nodes = np.atleast_2d(np.asarray(nodes, dtype=float))
    w_all = np.broadcast_to(np.asarray(weights, dtype=float) / nodes.shape[0], nodes.shape)
    total = np.zeros(x.shape[0])
    off = np.zeros(x.shape[0])
    lookup = _state_lookup(chain.keys)
    for w, g in zip(w_all.ravel(), nodes.ravel(), strict=True):
        img, fell = step(x, float(g))
        fell = np.asarray(fell, dtype=bool)
        s = lookup(chain.grid.keys(img))
        s[fell] = -1
        total += w * np.where(fell, 0.0, 1.0 + np.where(s >= 0, solution.mean_steps[np.maximum(s, 0)], 0.0))
        off += w * ((~fell) & (s < 0))
    return total, off
