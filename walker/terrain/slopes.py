"""The slope distribution of rough terrain: a normal law truncated to the admissible slopes.

Step k is taken on a slope ``gamma_k`` (rad) drawn independently from ``N(gamma, sigma^2)``,
truncated to ``(0, 0.1)`` by redrawing -- which is exactly the truncated normal law, so the
quadrature below integrates against the same distribution the Monte Carlo samples.

**Quadrature** (:func:`slope_quadrature`, :func:`normal_quadrature`): a stratified rule. The range
``mean +- width sd`` (clipped to the truncation) is cut into ``n`` bins of equal width, the two outer
bins reaching out to the truncation points so that no probability is lost; a bin's weight is its
exact probability. Each bin holds ``n_sub`` nodes, one at the probability midpoint of each of
``n_sub`` equal-probability slices of the bin; node set ``k`` (row ``k`` of the nodes) takes the
``k``-th slice of every bin. Each node set is then mapped affinely onto the law's exact mean and
variance (moment matching: midpoints sit nearer the mean than their bins' mass, a variance deficit
of about ``(bin width)^2 / 12``, and a lifetime grows as the noise shrinks). The Markov chain gives
row ``k`` to the ``k``-th sample point of a cell. Why bins of equal width, not Gauss--Hermite or
equal-probability nodes: the integrand (where the image of a stride lands, whether it falls) jumps
at slope thresholds, equal-width bins resolve the image curve ``gamma -> S(x; gamma)`` evenly out
into the tails that set the lifetime, and no node falls outside ``(0, 0.1)``. Measured on the AR(1)
of the tests (1600 cells, one sample point per cell): 64 bins overestimate the exit time by 1.5 %
without moment matching, by -0.05 % with it (32 bins: 0.25 %).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _checks
from .._checks import SLOPE_MAX, SLOPE_MIN
from .._checks import gamma as _check_mean
from .._checks import integer as _integer
from .._checks import real as _real

__all__ = ["SLOPE_MIN", "SLOPE_MAX", "check_sigma", "slope_quadrature", "draw_slopes", "normal_quadrature"]

DEFAULT_WIDTH = 6.0  # bins cover mean +- 6 sd; beyond, 2e-9 of the mass sits in the two outer bins


def check_sigma(sigma):
    """``sigma`` (rad) as a float in ``[0, 1]``; ``ValueError`` for negative, larger, non-finite or
    non-numbers (the same check as every noisy counter's)."""
    return _checks.sigma(sigma)


def normal_quadrature(mean, sd, n, n_sub=1, lo=-math.inf, hi=math.inf, *, width=DEFAULT_WIDTH):
    """Stratified rule for ``N(mean, sd^2)`` truncated to ``(lo, hi)`` (module docstring).

    **Arguments**: ``n`` bins of equal width over ``mean +- width sd`` (clipped to ``(lo, hi)``),
    ``n_sub`` node sets. **Returns** ``(nodes, weights)``: ``nodes`` ``(n_sub, n)`` (increasing
    along a row, every node strictly inside ``(lo, hi)``), ``weights`` ``(n,)``, the bins'
    probabilities (summing to 1), the same for every row. ``sd = 0``: one node at ``mean`` with
    weight 1 per row. ``ValueError`` for ``n`` or ``n_sub < 1``, ``sd < 0``, ``width <= 0`` or a
    mean outside ``(lo, hi)``.
    """
    n, n_sub = _integer("n", n, 1), _integer("n_sub", n_sub, 1)
    mean, sd, width = _real("mean", mean), _real("sd", sd), _real("width", width)
    if sd < 0:
        raise ValueError(f"sd must be >= 0, got {sd!r}")
    if not lo < mean < hi:
        raise ValueError(f"mean {mean} must lie inside ({lo}, {hi})")
    if width <= 0:
        raise ValueError(f"width must be > 0, got {width!r}")
    if sd == 0.0:
        return np.full((n_sub, 1), mean), np.array([1.0])
    # imported here, as scipy.optimize in walker.linearized: every CLI call imports walker, most
    # never need scipy.stats, and it is slow to import
    from scipy.stats import truncnorm

    law = truncnorm((lo - mean) / sd, (hi - mean) / sd, loc=mean, scale=sd)
    a, b = max(lo, mean - width * sd), min(hi, mean + width * sd)
    edges = a + (b - a) * np.arange(n + 1) / n
    edges[0], edges[-1] = lo, hi
    # The tails through the CDF below the mean and the survival function above it: 1 - F would
    # lose the upper tail's digits.
    cdf, sf = law.cdf(edges), law.sf(edges)
    lower = edges[1:] <= mean
    upper = edges[:-1] >= mean
    weights = np.where(lower, cdf[1:] - cdf[:-1], np.where(upper, sf[:-1] - sf[1:], 1.0 - cdf[:-1] - sf[1:]))
    frac = (np.arange(n_sub) + 0.5)[:, None] / n_sub
    below = cdf[:-1] + frac * weights  # probability below each node
    above = sf[:-1] - frac * weights  # and above it
    nodes = np.where(below < 0.5, law.ppf(np.minimum(below, 0.5)), law.isf(np.clip(above, 0.0, 0.5)))
    weights = weights / weights.sum()
    # Moment matching: a node at a bin's probability midpoint sits nearer the mean than the bin's
    # mass on average, so the rule's variance falls short by about (bin width)^2 / 12 (0.6 % at 64
    # bins), which lengthens lifetimes (0.4 % at gamma 0.011, sigma 0.001). An affine map of each
    # node set onto the law's mean and variance removes it and brings the fourth moment along.
    mu, var = law.mean(), law.var()
    m_k = nodes @ weights
    v_k = ((nodes - m_k[:, None]) ** 2) @ weights
    nodes = mu + (nodes - m_k[:, None]) * np.sqrt(var / v_k)[:, None]
    nodes = np.clip(nodes, np.nextafter(lo, hi), np.nextafter(hi, lo))
    return nodes, weights


def slope_quadrature(gamma, sigma, n, n_sub=1, *, width=DEFAULT_WIDTH):
    """Nodes (rad) and weights of the terrain's slope law ``N(gamma, sigma^2)`` truncated to (0, 0.1).

    **Arguments**: ``gamma``: mean slope (rad, in (0, 0.1)); ``sigma``: standard deviation (rad,
    >= 0) before truncation; ``n``: bins; ``n_sub``: node sets (one per sample point of a cell).
    **Returns** ``(nodes, weights)`` as :func:`normal_quadrature` (module docstring: the rule).
    """
    return normal_quadrature(_check_mean(gamma), sigma, n, n_sub, SLOPE_MIN, SLOPE_MAX, width=width)


def draw_slopes(gamma, sigma, size, rng):
    """``size`` slopes (rad) from ``N(gamma, sigma^2)``, each redrawn until it lies in (0, 0.1).

    ``rng``: a ``numpy.random.Generator``. ``sigma = 0`` gives ``gamma`` exactly. This is the law
    the noisy step counter samples (its stream differs); used by the chain's pilot and the tests.
    """
    g, s = _check_mean(gamma), check_sigma(sigma)
    out = np.full(size, g)
    if s == 0.0:
        return out
    bad = np.ones(out.shape, dtype=bool)
    while bad.any():
        out[bad] = g + s * rng.standard_normal(int(bad.sum()))
        bad = ~((out > SLOPE_MIN) & (out < SLOPE_MAX))
    return out
