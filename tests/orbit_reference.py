"""Independent algorithms on a stride map, for reference values that do not come from walker's own
orbit, doubling, attractor or Lyapunov code.

Everything here takes the map as an argument: ``step(z, gamma) -> z_next`` on one point
``z = (theta1, theta1')`` (NaN where the walker fell). Two maps are provided: :func:`walker_map`
(walker's Taylor integrator, fast: the algorithm is then the independent part) and :func:`scipy_map`
(``reference.ref_stride``: scipy DOP853 and the paper's equations written again, so that the map is
independent too; about 10 ms a stride). None of the functions below calls ``walker.orbits``,
``walker.doubling``, ``walker.attractor`` or ``walker.bifurcation``.

* :func:`fixed_point`: Newton on ``S^p(z) - z`` with a Richardson-extrapolated central-difference
  Jacobian (steps ``h`` and ``2 h``, error O(h^4) plus rounding ``eps_map / h``);
* :func:`flip_slope`: the slope where an eigenvalue of the Jacobian of ``S^p`` at the period-p orbit
  crosses -1, by Brent's method on ``min Re(mu) + 1`` (an eigenvalue criterion, where walker uses
  ``1 + tr J + det J``);
* :func:`brute_force_period`: the smallest p with ``|z_{k+p} - z_k| <= tol`` over a long tail;
* :func:`benettin_lyapunov`: the two-trajectory (Benettin) estimate of the largest Lyapunov
  exponent: a companion orbit at distance ``d0`` is renormalized after every step; no Jacobian.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

import walker


def walker_map(z, gamma):
    """S by walker's integrator (``walker.stride``) on one point (NaN in, NaN out)."""
    if not np.all(np.isfinite(z)):
        return np.full(2, np.nan)
    a, b, _, _ = walker.stride(float(z[0]), float(z[1]), gamma)
    return np.array([a, b])


def scipy_map(z, gamma, rtol=1e-13, atol=1e-13, max_step=0.05):
    """S by the independent scipy reference (``reference.ref_stride``, DOP853) on one point (NaN in,
    NaN out)."""
    from reference import ref_stride

    if not np.all(np.isfinite(z)):
        return np.full(2, np.nan)
    a, b, _, _ = ref_stride(float(z[0]), float(z[1]), gamma, rtol=rtol, atol=atol, max_step=max_step)
    return np.array([a, b])


def power(step, z, gamma, p):
    """``S^p(z)``."""
    z = np.asarray(z, dtype=float)
    for _ in range(p):
        z = step(z, gamma)
    return z


def jacobian(step, z, gamma, p, h=3e-6):
    """Jacobian of ``S^p`` at ``z``: central differences at ``h`` and ``2 h``, Richardson-combined."""

    def central(hh):
        cols = []
        for e in np.eye(2):
            cols.append((power(step, z + hh * e, gamma, p) - power(step, z - hh * e, gamma, p)) / (2 * hh))
        return np.array(cols).T

    return (4.0 * central(h) - central(2.0 * h)) / 3.0


def fixed_point(step, guess, gamma, p, *, h=3e-6, tol=1e-13, max_iter=30):
    """A point of the period-``p`` orbit near ``guess`` by Newton on ``S^p(z) - z``.

    Returns ``(z, J)``: the point and the Jacobian of ``S^p`` there. Raises ``RuntimeError`` when
    Newton does not reach ``|S^p(z) - z| <= tol``."""
    z = np.asarray(guess, dtype=float).copy()
    for _ in range(max_iter):
        r = power(step, z, gamma, p) - z
        if not np.all(np.isfinite(r)):
            raise RuntimeError(f"the orbit fell at gamma={gamma}")
        jac = jacobian(step, z, gamma, p, h)
        if np.max(np.abs(r)) <= tol:
            return z, jac
        z = z - np.linalg.solve(jac - np.eye(2), r)
    raise RuntimeError(f"Newton did not converge at gamma={gamma}: residual {np.max(np.abs(r)):.2e}")


def flip_slope(step, guess, lo, hi, p, *, h=3e-6, xtol=1e-13):
    """Slope in ``[lo, hi]`` where an eigenvalue of the Jacobian of ``S^p`` at the period-``p`` orbit
    crosses -1 (Brent on ``min Re(mu) + 1``; each solve is seeded from the last). Returns
    ``(gamma, z)``."""
    last = {"z": np.asarray(guess, dtype=float)}

    def f(g):
        z, jac = fixed_point(step, last["z"], g, p, h=h)
        last["z"] = z
        return float(np.min(np.linalg.eigvals(jac).real) + 1.0)

    g = brentq(f, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
    return g, last["z"]


# Hand-picked brackets of the first three flips (periods 1, 2, 4): from the paper's figures (period 2
# at 0.016, period 4 at 0.0178, chaos at 0.019) and a coarse scan; each holds one flip.
FLIP_BRACKETS = [(0.0145, 0.0155), (0.0170, 0.0180), (0.0181, 0.0182)]


def cascade_flips(step, cascade, *, xtol=1e-13):
    """The first ``len(cascade.bifurcations)`` (at most 3) flips located by :func:`flip_slope` on the
    map ``step`` inside FLIP_BRACKETS; walker's cascade orbit points (a ``walker.Cascade``) serve only
    as Newton's first guesses. Returns an array of slopes."""
    return np.array(
        [
            flip_slope(step, b.orbit.points[0], lo, hi, b.period, xtol=xtol)[0]
            for b, (lo, hi) in zip(cascade.bifurcations, FLIP_BRACKETS, strict=False)
        ]
    )


def brute_force_period(points, max_period=64, tol=1e-9, tail=256):
    """Smallest p <= ``max_period`` with ``max |z_{k+p} - z_k| <= tol`` over the last ``tail``
    samples of ``points`` (n, 2); 0 when there is none."""
    z = np.asarray(points, dtype=float)[-(tail + max_period) :]
    for p in range(1, max_period + 1):
        if np.max(np.abs(z[p:] - z[:-p])) <= tol:
            return p
    return 0


def benettin_lyapunov(starts, gamma, n_steps, *, d0=1e-8, skip=100, seed=0):
    """Largest Lyapunov exponent (per step) by the two-trajectory method, from each of ``starts``
    (m, 2) at once: a companion at distance ``d0`` in a random direction, renormalized to ``d0`` after
    every step; the exponent of each orbit is the mean of ``log(d / d0)`` after the first ``skip``
    steps (the companion aligning with the unstable direction). Returns the (m,) per-orbit exponents.
    Raises ``RuntimeError`` if an orbit falls."""
    z = np.array(starts, dtype=float)
    m = z.shape[0]
    ang = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, m)
    w = z + d0 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    total = np.zeros(m)
    for k in range(n_steps):
        both = np.concatenate([z, w])
        th, dth, _, _ = walker.stride(both[:, 0], both[:, 1], gamma)
        if not np.all(np.isfinite(th)):
            raise RuntimeError(f"an orbit fell at step {k} (gamma={gamma})")
        zn = np.stack([th[:m], dth[:m]], axis=1)
        d = np.stack([th[m:], dth[m:]], axis=1) - zn
        dist = np.hypot(d[:, 0], d[:, 1])
        if k >= skip:
            total += np.log(dist / d0)
        z, w = zn, zn + d * (d0 / dist)[:, None]
    return total / (n_steps - skip)
