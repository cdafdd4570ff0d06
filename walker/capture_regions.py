"""Capture regions of a stable periodic orbit: ellipses around its points that S^p maps into
themselves, measured rather than guessed.

Coordinates: points of T(H) as ``(theta1, theta1')`` (rad, rad per sqrt(l/g)).

For each orbit point ``z`` with Jacobian ``J`` of S^p, the *adapted* coordinates are
``u = W (x - z)`` with ``W = V^-1``, ``V`` the eigenvectors of ``J`` (each of unit length) or, for a
complex pair ``lambda = a + ib`` with eigenvector ``v``, ``V = [Re v, Im v] / |Re v|``. In them the
linear part ``L = W J V`` contracts the Euclidean norm by ``rho_a = |L|_2`` (the spectral radius for a
diagonalizable ``J``), with no transient growth -- which is what the round ball of
:func:`walker.capture_radius` pays for with its factor ``1 / kappa``. With
``C = sup |W (S^p(z + V u) - z) - L u| / |u|^2`` over ``|u| <= s`` (the quadratic remainder),
``|S^p(z + V u) - z|_a <= (rho_a + C s) |u|``, so the region ``|u| < s`` is mapped into itself and
every orbit in it converges to ``z`` once ``s <= margin (1 - rho_a) / C``. ``C`` is *measured*: the
remainder on ``n_dirs`` directions at radii ``s/4, s/2, s``, and ``s`` is lowered until it satisfies
the bound with the ``C`` measured up to it (a point that falls within p steps makes the radius
shrink). It is a numerical check, not a proof; ``margin = 1/2`` leaves a factor 2 for what the
sampled directions miss. The labels it gives are compared with the plain rule by the tests and by
``benchmarks/accuracy.py``.

``horizon``: strides an orbit must still have to go when it is captured, so that the end state
given (the orbit point at the phase of step n_max) is within ``end_tol`` of the one the plain rule
reaches: from ``|u| = s``, each period maps ``|u|`` to at most ``(rho_a + C |u|) |u|``, iterated
until ``|V| |u| <= end_tol``. An orbit that enters a region with fewer strides left is simply
integrated on.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import _checks
from .orbits import iterate_map, map_jacobian
from .stride import _check_gamma
from .stride import check_settings as _check_settings

__all__ = ["OrbitRegions", "orbit_regions"]

S_MAX = 1e-2  # largest radius tried (adapted coordinates)


class OrbitRegions(NamedTuple):
    """``bases`` (p, 2, 2): ``W`` of each orbit point; ``radii`` (p,): ``s`` (adapted coordinates; 0:
    no region); ``rates`` (p,): ``q = rho_a + C s`` per period; ``reach`` (p,): ``s |V|``, the
    region's largest Euclidean distance from its point (rad); ``horizon``: strides (see module
    docstring)."""

    bases: np.ndarray
    radii: np.ndarray
    rates: np.ndarray
    reach: np.ndarray
    horizon: int


def _adapted(J):
    lam, vec = np.linalg.eig(J)
    if np.iscomplexobj(lam) and abs(lam[0].imag) > 1e-14 * max(abs(lam[0]), 1e-300):
        v = vec[:, 0]
        V = np.column_stack([v.real, v.imag]) / np.linalg.norm(v.real)
    else:
        V = np.real(vec)
        V = V / np.linalg.norm(V, axis=0)
    return V


def _remainder(z, V, W, L, s, gamma, period, n_dirs, settings, model=None):
    """Largest ``|W (S^p(z + V u) - z) - L u| / |u|^2`` over the sampled ``u`` with ``|u| <= s``
    (inf when one of them falls)."""
    a = np.linspace(0.0, 2.0 * np.pi, n_dirs, endpoint=False)
    dirs = np.column_stack([np.cos(a), np.sin(a)])
    u = np.concatenate([f * s * dirs for f in (0.25, 0.5, 1.0)])
    end, _, fell = iterate_map(z + u @ V.T, gamma, period, settings=settings, model=model)
    if fell.any():
        return math.inf
    rem = (end - z) @ W.T - u @ L.T
    return float(np.max(np.linalg.norm(rem, axis=1) / np.sum(u * u, axis=1)))


def orbit_regions(gamma, points, period, *, settings=None, margin=0.5, n_dirs=32, end_tol=1e-12, model=None):
    """:class:`OrbitRegions` of the stable period-``period`` orbit through ``points`` ((p, 2), in
    orbit order) at slope ``gamma``. Points where S^p does not contract in the adapted norm get
    radius 0. ``model``: a :class:`walker.models.Model` (None: the paper's model), whose S^p the
    regions are of. Raises ``ValueError`` for a margin outside (0, 1) or points of the wrong shape."""
    _check_gamma(gamma, model)
    period = _checks.integer("period", period, 1)
    _check_settings(settings)
    z_all = _checks.points("points", points)
    if z_all.shape[0] != period:
        raise ValueError(
            f"points must be the period's ({period}, 2) orbit points, got {z_all.shape[0]} points"
        )
    if not 0.0 < _checks.real("margin", margin) < 1.0:
        raise ValueError(f"margin must be in (0, 1), got {margin!r}")
    n_dirs = _checks.integer("n_dirs", n_dirs, 1)
    end_tol = _checks.positive("end_tol", end_tol)
    p = z_all.shape[0]
    bases, radii, rates, reach = np.zeros((p, 2, 2)), np.zeros(p), np.ones(p), np.zeros(p)
    steps_needed = 0
    for k, z in enumerate(z_all):
        J = map_jacobian(z, gamma, p, settings=settings, model=model)
        if not np.all(np.isfinite(J)):
            continue
        V = _adapted(J)
        if not (np.all(np.isfinite(V)) and abs(np.linalg.det(V)) > 1e-8):
            continue  # (nearly) defective: no adapted basis worth the name
        W = np.linalg.inv(V)
        L = W @ J @ V
        rho = float(np.linalg.norm(L, 2))
        bases[k] = W
        if not rho < 1.0:
            continue
        s = S_MAX
        for _ in range(12):  # lower s until the remainder measured up to s allows it
            C = _remainder(z, V, W, L, s, gamma, p, n_dirs, settings, model)
            bound = margin * (1.0 - rho) / C if C > 0 else S_MAX
            if bound >= s:
                break
            s = max(bound, s / 16.0)
        else:
            s = 0.0
        if s > 0:
            norm_v = float(np.linalg.norm(V, 2))  # |x - z| <= |V| |u|
            radii[k], rates[k], reach[k] = s, rho + C * s, s * norm_v
            u, periods = s, 0
            while norm_v * u > end_tol and periods < 100_000:
                u, periods = (rho + C * u) * u, periods + 1
            steps_needed = max(steps_needed, p * periods)
    return OrbitRegions(bases, radii, rates, reach, int(steps_needed))
