"""Boundary refinement of one grid tile: a coarse lattice, halved level by level where it disagrees,
and the tile's border, then grown along every label boundary until both sides of it are computed.

Pure (no IO): the caller passes the kernel ``compute(rows, cols) -> (steps, theta1_end, dtheta1_end,
fall)`` over integer grid indices (1-D arrays; indices outside the grid are points of the same
lattice beyond the window) and ``start(rows, cols) -> (theta1, dtheta1)``, the grid points. A
point's *label* is its ``(steps, fall)`` pair.

**Algorithm** (:func:`refine_tile`), for a tile covering fine rows ``[j0, j1)`` and columns
``[i0, i1)``, ``refine = R`` and ``margin = M``. The tile works on its *region*: the coarse cells
that cover it plus a halo of ``M`` more (so that tiles stay independent and resumable: nothing is
read from a neighbour). Beyond the coarse lattice it computes points of the tile only.

1. *Coarse lattice*: the kernel runs on every fine point of the region whose row and column are
   multiples of ``R`` (a global lattice: neighbouring tiles see the same samples).
2. *Levels* ``s = R, R/2, R/4, ..., 1`` (halving while ``s`` is even, then straight to 1): a cell of
   the ``s``-lattice (``s x s`` points, four samples at its corners) is **uniform** when all samples of
   its block carry one label; the block is the cell's corners plus ``M`` samples beyond them on every
   side at the top level ``s = R``, the corners alone below. The points of the next lattice inside a
   uniform cell get its label (filled, ``computed = False``). In a cell that is not uniform:

   - where the block is the bare corners and the level halves (every level below the top, and the
     top one when ``M = 0``) -- *bisection*: its centre is computed, and the midpoint of each of its
     sides whose two ends disagree; a midpoint whose ends agree takes their label (filled). Growth
     (step 4) then computes whatever of those filled points lies next to another label, so the
     invariant below does not depend on this choice; what it saves is the points of a cell with
     disagreeing corners that lie next to no boundary (about half of what the levels compute;
     ``docs/refinement.md`` has the measurements);
   - otherwise (the top level with ``M >= 1``, so that the margin keeps its meaning, or a jump by
     more than 2 to the last level): every new point of the cell is computed.

   Computed means in the tile; outside it, such points take the nearest corner's label and only
   serve as guesses for the cells they bound. (Computing them would change nothing in the tile:
   every point of the tile next to one is on its border, computed in step 3; and the neighbouring
   tile computes them as its own border.)
3. *Border*: the tile's outermost rows and columns are computed (``4 (n - 1)`` points of an
   ``n x n`` tile: 0.8 % at 512^2), so that a feature crossing a tile seam, or entering the window
   from outside, is met where it crosses.
4. *Growth*: while two 8-adjacent points of the tile carry different labels and one of them was
   filled, the filled one is computed; each pass checks only the neighbours of the points
   computed in the previous one, so a feature is followed along its whole length from wherever it was
   found.

**Invariant** (tested): in the result, any two 8-adjacent points of the tile with different labels
were both computed; and since two 8-adjacent points of different tiles are both on
their tiles' borders, the same holds for the whole grid assembled from the tiles. Hence every label
region of the grid (8-connected) that contains one computed or correctly filled point is exact
throughout: an error can survive only in a region that is filled *entirely* with the label of
everything around it. That is the **unsafe case**: islands and slits or stripes inside a tile that
contain no point the levels computed (no sample of any level, no centre of a cell whose samples
disagree, no midpoint between two samples that disagree; with ``M >= 1``, no point of a top-level
cell next to a disagreement) and no point of the tile's border -- in practice features narrower
than the lattice spacing ``R`` in every direction (for example isolated single points of a fractal
boundary), or thin features lying between two sample rows or columns. Results depend on the tiling only
there (a feature that one tiling's borders cross is caught, and missed by another). ``M >= 1`` also
computes the cells next to any disagreement of the coarse lattice, which catches islands near other
features; ``R = 1`` computes every point.

**Audit** (``audit = f > 0``, :func:`audit_summary`): after growth, each filled point of the tile is
drawn with probability ``f`` (a generator seeded by the tile's origin: the same points on every run)
and computed. Its code in ``TileResult.audit`` says whether the label it had been given was right (1)
or wrong (2); a wrong one breaks the invariant, so growth runs again from it and recovers the
feature it belongs to. The fraction of wrong draws estimates, with a confidence bound, how many
points refinement filled wrongly -- on grids too large to compute in full, where the unsafe case
cannot otherwise be measured.

**End states** of filled points: ``steps == 0`` -> the start point itself (exact: the kernel returns
the start point for an orbit that takes no step); ``steps == n_max`` -> the end state of the samples
its label came from if they agree to ``end_tol`` (1e-12: they all reached the same point of a stable
orbit, e.g. by early capture): the cell's block for a point inside a uniform cell, the side's two
ends for a midpoint filled by bisection; else NaN (a chaotic attractor,
or a periodic one reached at different phases: the label is as safe as any other filled label, the
end state is not known without the orbit); ``0 < steps < n_max`` -> NaN. ``computed`` says which end
states are real.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import NamedTuple

import numpy as np

__all__ = [
    "REFINE_RULE",
    "AUDIT_RULE",
    "TileResult",
    "AuditSummary",
    "coarse_span",
    "levels",
    "labels",
    "unresolved_pairs",
    "refine_tile",
    "audit_summary",
]

END_TOL = 1e-12
# What a refined store says of itself (attrs ``refine_rule``, ``audit_rule``): this module's
# docstring, in short.
REFINE_RULE = (
    "boundary refinement (walker.refine): the kernel ran on every refine-th row and column; then, "
    "halving the lattice spacing level by level, in every cell whose samples disagree in steps or "
    "fall: on its centre and on the midpoint of each side whose two ends disagree (bisection; a "
    "midpoint whose ends agree takes their label), or, at the coarsest level with refine_margin >= 1 "
    "(a cell any of whose block of (2 refine_margin + 2)^2 samples disagree) and on a last jump by "
    "more than 2, on all its new points; then on the tile's outermost rows and columns; then on every "
    "filled point 8-adjacent to a point of another label, until the tile has none (any two neighbours "
    "of different labels, within a tile or across a seam, were both computed). Other points "
    "(computed=False) carry the label of the samples around them; their end state is the start point "
    "(steps == 0), the samples' (steps == n_max, where the samples the label came from agree within "
    "1e-12) or NaN (any other case: not provable without the orbit)"
)
AUDIT_RULE = (
    "refine_audit: after refinement, each filled point was drawn with probability refine_audit "
    "(a generator seeded by its tile's origin) and computed; refine_audit = 1 where the label it had "
    "been given was right, 2 where it was wrong (growth then ran again from it), 0 not drawn; "
    "walker.refine.audit_summary(refine_audit, attrs['refine_audit']) estimates the fraction of the "
    "grid refinement alone got wrong, with a confidence bound"
)
_NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1))


class TileResult(NamedTuple):
    """One tile: ``steps``, ``fall``, ``theta1_end``, ``dtheta1_end`` and ``computed`` (bool: the kernel
    ran for that point), arrays of the tile's shape; ``n_kernel``: points the kernel ran on, the
    coarse samples outside the tile included; ``audit`` (int8, the tile's shape): 0 = not drawn by
    the audit, 1 = drawn and its filled label was right, 2 = drawn and it was wrong (all 0 without
    an audit)."""

    steps: np.ndarray
    fall: np.ndarray
    theta1_end: np.ndarray
    dtheta1_end: np.ndarray
    computed: np.ndarray
    n_kernel: int
    audit: np.ndarray


def labels(steps, fall) -> np.ndarray:
    """The label of each point, ``steps * 256 + fall`` (int32; fall codes are 0..5): two points
    carry the same label exactly when both their ``steps`` and their ``fall`` agree."""
    return np.asarray(steps).astype(np.int32) * 256 + np.asarray(fall)


def coarse_span(start: int, stop: int, refine: int, halo: int) -> tuple[int, int]:
    """Coarse indices ``(c0, c1)`` (inclusive) of the samples covering the fine points ``[start,
    stop)``: their cells' corners plus ``halo`` samples on each side."""
    return start // refine - halo, (stop - 1) // refine + 1 + halo


def levels(refine: int) -> Iterator[tuple[int, int]]:
    """The lattice spacings ``(s, t)`` of each level, coarse to fine: ``s`` halves while it is even,
    then goes to 1 (``refine = 12``: (12, 6), (6, 3), (3, 1))."""
    s = int(refine)
    while s > 1:
        t = s // 2 if s % 2 == 0 else 1
        yield s, t
        s = t


def _block_range(v: np.ndarray, m: int) -> np.ndarray:
    """max - min of ``v`` over each cell's block (its four corners and ``m`` samples beyond them,
    clipped at the array's edges); element ``[a, b]`` is the cell whose lower-left corner is ``v[a, b]``."""
    if m == 0:  # the four corners: plain slices, no filter
        q = (v[:-1, :-1], v[1:, :-1], v[:-1, 1:], v[1:, 1:])
        return np.maximum.reduce(q) - np.minimum.reduce(q)
    from scipy.ndimage import maximum_filter, minimum_filter

    k = 2 * m + 2
    hi = maximum_filter(v, size=k, origin=-1, mode="nearest")
    lo = minimum_filter(v, size=k, origin=-1, mode="nearest")
    return (hi - lo)[:-1, :-1]


def _pairs(lab: np.ndarray) -> Iterator[tuple[tuple[slice, slice], tuple[slice, slice], np.ndarray]]:
    """For each of the four directions of 8-adjacency: (slices of the first points, slices of their
    neighbours, where the two labels differ)."""
    n = slice(None)
    for a, b in (
        ((slice(1, None), n), (slice(None, -1), n)),
        ((n, slice(1, None)), (n, slice(None, -1))),
        ((slice(1, None), slice(1, None)), (slice(None, -1), slice(None, -1))),
        ((slice(1, None), slice(None, -1)), (slice(None, -1), slice(1, None))),
    ):
        yield a, b, lab[a] != lab[b]


def unresolved_pairs(labels: np.ndarray, computed: np.ndarray) -> np.ndarray:
    """Boolean mask of the points that break the invariant: 8-adjacent to a point of another label
    while one of the two was not computed (an empty mask for every result of :func:`refine_tile`)."""
    out = np.zeros(labels.shape, bool)
    for a, b, diff in _pairs(labels):
        bad = diff & ~(computed[a] & computed[b])
        out[a] |= bad
        out[b] |= bad
    return out


class _Region:
    """The tile's region on the fine lattice: local index ``(r, c)`` is grid index ``(g0 + r, h0 + c)``;
    ``lab``: :func:`labels`; ``allowed``: the tile, the only points beyond the coarse lattice the
    kernel may run on."""

    def __init__(self, compute, start, origin, shape, tile):
        self.compute, self.start, (self.g0, self.h0) = compute, start, origin
        self.lab = np.zeros(shape, np.int32)
        self.th = np.full(shape, np.nan)
        self.dth = np.full(shape, np.nan)
        self.computed = np.zeros(shape, bool)
        (r0, r1), (c0, c1) = tile
        self.allowed = np.zeros(shape, bool)
        self.allowed[r0:r1, c0:c1] = True

    def run(self, r: np.ndarray, c: np.ndarray) -> None:
        s, a, b, f = (np.asarray(x) for x in self.compute(r + self.g0, c + self.h0))
        self.th[r, c], self.dth[r, c] = a, b
        self.lab[r, c] = labels(s, f)
        self.computed[r, c] = True


def _level(reg: _Region, s: int, t: int, m: int, n_max: int, end_tol: float) -> None:
    """From the ``s``-lattice to the ``t``-lattice: fill the new points of uniform cells, compute
    (or, outside the tile, guess) those of the others. (End states of filled points with
    ``steps == 0`` are set once at the end.)"""
    sub = (slice(None, None, s), slice(None, None, s))
    lab_s = reg.lab[sub]
    uniform = _block_range(lab_s, m) == 0
    k = s // t
    A, B = uniform.shape

    def per_point(cells):  # cell values -> every t-point of the cell (the far edges: the last cell's)
        return np.pad(np.repeat(np.repeat(cells, k, 0), k, 1), ((0, 1), (0, 1)), mode="edge")

    value = per_point(lab_s[:A, :B])  # a filled point's label: its cell's lower-left corner
    bisect = k == 2 and m == 0
    if bisect:
        # halving: the centre of every cell that is not uniform, and the midpoint of every side
        # whose two ends disagree; a side whose ends agree takes their label. Growth then computes
        # whatever of the rest lies next to another label, so the invariant does not depend on it.
        need = np.zeros((A * k + 1, B * k + 1), bool)
        need[1::2, 1::2] = ~uniform
        need[0::2, 1::2] = lab_s[:, :-1] != lab_s[:, 1:]
        need[1::2, 0::2] = lab_s[:-1, :] != lab_s[1:, :]
        value[0::2, 1::2], value[1::2, 0::2] = lab_s[:, :-1], lab_s[:-1, :]
    else:
        # a t-point needs computing when any cell whose closure holds it is not uniform
        inner = np.repeat(np.repeat(~uniform, k, 0), k, 1)
        need = np.zeros((A * k + 1, B * k + 1), bool)
        for dr in (0, 1):
            for dc in (0, 1):
                need[dr : dr + A * k, dc : dc + B * k] |= inner
    new = (np.arange(A * k + 1) % k != 0)[:, None] | (np.arange(B * k + 1) % k != 0)[None, :]
    fill = new & ~need

    fine = (slice(None, None, t), slice(None, None, t))
    np.copyto(reg.lab[fine], value, where=fill)
    walk_s = lab_s // 256 == n_max
    if walk_s.any():  # B: the end state of the samples that gave the label, where they agree
        th_s, dth_s = reg.th[sub], reg.dth[sub]
        with np.errstate(invalid="ignore"):
            agree = (_block_range(np.nan_to_num(th_s, nan=np.inf), m) <= end_tol) & (
                _block_range(np.nan_to_num(dth_s, nan=np.inf), m) <= end_tol
            )
        walk = fill & per_point(uniform & walk_s[:A, :B] & agree)  # a cell's block
        ends = [per_point(e[:A, :B]) for e in (th_s, dth_s)]
        if bisect:  # a side's two ends (NaN end states never agree)
            for sl, a, b in (
                ((slice(0, None, 2), slice(1, None, 2)), np.s_[:, :-1], np.s_[:, 1:]),
                ((slice(1, None, 2), slice(0, None, 2)), np.s_[:-1, :], np.s_[1:, :]),
            ):
                same = walk_s[a] & walk_s[b]
                same &= (np.abs(th_s[a] - th_s[b]) <= end_tol) & (np.abs(dth_s[a] - dth_s[b]) <= end_tol)
                walk[sl] = fill[sl] & same
                ends[0][sl], ends[1][sl] = th_s[a], dth_s[a]
        for e, v in zip((reg.th, reg.dth), ends, strict=True):
            np.copyto(e[fine], v, where=walk)

    allowed = reg.allowed[fine]
    r, c = np.nonzero(new & need & ~allowed)
    if r.size:
        a, b = np.minimum(r // k, A - 1), np.minimum(c // k, B - 1)
        near_r = np.where(2 * (r - a * k) > k, a + 1, a) * s
        near_c = np.where(2 * (c - b * k) > k, b + 1, b) * s
        reg.lab[r * t, c * t] = reg.lab[near_r, near_c]

    r, c = np.nonzero(new & need & allowed)
    if r.size:
        reg.run(r * t, c * t)


def _border(reg: _Region, tile: tuple[tuple[int, int], tuple[int, int]]) -> None:
    """Compute the tile's outermost rows and columns where they were filled: any two 8-adjacent
    points of different tiles are then both computed, so the invariant holds across tile seams
    (and a feature entering the window from outside is caught where it enters)."""
    (r0, r1), (c0, c1) = tile
    edge = np.zeros(reg.lab.shape, bool)
    edge[r0:r1, c0:c1] = True
    edge[r0 + 1 : r1 - 1, c0 + 1 : c1 - 1] = False
    r, c = np.nonzero(edge & ~reg.computed)
    if r.size:
        reg.run(r, c)


def _grow(reg: _Region) -> None:
    """Compute filled points of the tile 8-adjacent to a point of another label until none is left
    (the invariant)."""
    lab, computed, allowed = reg.lab, reg.computed, reg.allowed
    nr, nc = lab.shape
    flat_lab, flat_comp, flat_ok = lab.ravel(), computed.ravel(), allowed.ravel()
    # first the filled members of every offending pair, then only the neighbours of what changed
    r, c = np.nonzero(unresolved_pairs(lab, computed) & ~computed & allowed)
    while r.size:
        reg.run(r, c)
        p_all = r * nc + c
        found = []
        for dr, dc in _NEIGHBOURS:
            rr, cc = r + dr, c + dc
            ok = (rr >= 0) & (rr < nr) & (cc >= 0) & (cc < nc)
            q, p = rr[ok] * nc + cc[ok], p_all[ok]
            found.append(q[~flat_comp[q] & flat_ok[q] & (flat_lab[q] != flat_lab[p])])
        q = np.unique(np.concatenate(found))
        r, c = q // nc, q % nc


def refine_tile(
    compute: Callable,
    start: Callable,
    rows: tuple[int, int],
    cols: tuple[int, int],
    refine: int,
    margin: int,
    n_max: int,
    *,
    audit: float = 0.0,
    end_tol: float = END_TOL,
) -> TileResult:
    """Labels of the fine points ``rows = (j0, j1)`` x ``cols = (i0, i1)`` by boundary refinement
    (module docstring: algorithm, invariant, unsafe case, audit, end states). ``compute`` and
    ``start`` as in the module docstring; ``refine >= 1``, ``margin >= 0``; ``n_max``: the step cap
    (``steps == n_max`` is B); ``audit``: the probability in [0, 1] with which each filled point of
    the tile is drawn and computed."""
    R, M = int(refine), int(margin)
    if R < 1 or M < 0:
        raise ValueError("refine must be >= 1 and margin >= 0")
    if not 0.0 <= audit <= 1.0:
        raise ValueError("audit must be a probability in [0, 1]")
    (j0, j1), (i0, i1) = rows, cols
    cj0, cj1 = coarse_span(j0, j1, R, M)
    ci0, ci1 = coarse_span(i0, i1, R, M)
    g0, h0 = cj0 * R, ci0 * R
    shape = ((cj1 - cj0) * R + 1, (ci1 - ci0) * R + 1)
    tile = ((j0 - g0, j1 - g0), (i0 - h0, i1 - h0))
    reg = _Region(compute, start, (g0, h0), shape, tile)
    r, c = np.meshgrid(np.arange(0, shape[0], R), np.arange(0, shape[1], R), indexing="ij")
    reg.run(r.ravel(), c.ravel())
    for s, t in levels(R):
        _level(reg, s, t, M if s == R else 0, n_max, end_tol)
    _border(reg, tile)
    _grow(reg)
    out = (slice(*tile[0]), slice(*tile[1]))
    codes = _audit(reg, out, (j0, i0), audit)
    lab = reg.lab[out]
    steps, fall = (lab >> 8).astype(np.int16), (lab & 255).astype(np.int8)
    r, c = np.nonzero(~reg.computed[out] & (steps == 0))
    r, c = r + tile[0][0], c + tile[1][0]
    if r.size:  # filled points that take no step: their end state is their start point
        reg.th[r, c], reg.dth[r, c] = reg.start(r + g0, c + h0)
    return TileResult(
        steps,
        fall,
        reg.th[out].copy(),
        reg.dth[out].copy(),
        reg.computed[out].copy(),
        int(np.count_nonzero(reg.computed)),
        codes,
    )


def _audit(reg: _Region, out: tuple[slice, slice], origin: tuple[int, int], p: float) -> np.ndarray:
    """Compute a random draw (probability ``p``) of the tile's filled points; their audit codes (tile
    shape). Growth runs again where a drawn label was wrong."""
    codes = np.zeros(reg.lab[out].shape, np.int8)
    if p <= 0:
        return codes
    rng = np.random.default_rng([int(origin[0]), int(origin[1])])  # grid indices are >= 0
    r, c = np.nonzero(~reg.computed[out] & (rng.random(codes.shape) < p))
    if r.size:
        r0, c0 = out[0].start, out[1].start
        given = reg.lab[r + r0, c + c0].copy()
        reg.run(r + r0, c + c0)
        wrong = reg.lab[r + r0, c + c0] != given
        codes[r, c] = np.where(wrong, 2, 1)
        if wrong.any():
            _grow(reg)
    return codes


class AuditSummary(NamedTuple):
    """What an audit says of a refined grid of ``n_points``: ``drawn`` filled points computed, of
    which ``wrong`` had been given a wrong label; ``rate`` = wrong / drawn and its one-sided
    Clopper-Pearson ``rate_upper`` bound at ``confidence``; ``grid_fraction`` = wrong / (p n_points),
    the estimated fraction of all grid points that refinement alone (without the audit's
    corrections) would have got wrong, and its bound ``grid_fraction_upper`` (``drawn / p`` stands
    for the number of points filled before the audit: relative error about ``drawn ** -0.5``). The
    draws and the growth after them only correct, so the stored grid has no more wrong points than
    refinement alone would have left."""

    drawn: int
    wrong: int
    rate: float
    rate_upper: float
    grid_fraction: float
    grid_fraction_upper: float
    confidence: float


def audit_summary(codes, p: float, confidence: float = 0.95) -> AuditSummary:
    """:class:`AuditSummary` of the audit codes of a whole grid (``TileResult.audit``, or a refined
    steps store's ``refine_audit`` variable) drawn with probability ``p`` (the store's attr
    ``refine_audit``)."""
    from scipy.stats import beta

    if not 0.0 < p <= 1.0:
        raise ValueError("p must be the audit's probability, in (0, 1]")
    codes = np.asarray(codes)
    drawn, wrong = int(np.count_nonzero(codes)), int(np.count_nonzero(codes == 2))
    if drawn == 0:
        rate, upper = float("nan"), 1.0
    else:
        rate = wrong / drawn
        upper = 1.0 if wrong == drawn else float(beta.ppf(confidence, wrong + 1, drawn - wrong))
    # drawn / p estimates how many points were filled before the audit
    filled = drawn / p
    n = codes.size
    return AuditSummary(
        drawn, wrong, rate, upper, wrong / p / n, upper * filled / n if drawn else 1.0, confidence
    )
