"""Heelstrike location on one integrator step: the scan of the step's polynomial and its root finders.

The integrator (:mod:`walker.integrate`, and the lane engine of :mod:`walker.lanes`) hands over the
step's position polynomials of ``x = theta1 - gamma`` and ``theta2``; the heelstrike function
``g = 2 theta1 - theta2`` is a polynomial of the same degree. :func:`locate_heelstrike` finds the first
admissible heelstrike (``g`` crossing zero downwards with ``theta1 < 0``) on the step, or the hip
reaching the ground (``theta1 = -pi/2``) before it; ``docs/NUMERICS.md`` ("Heelstrike location") has
the method and why no contact is stepped over.

Everything here is scalar code compiled without fast-math flags: the single-point kernel and the lane
engine call the same functions and get the same roots, bit for bit.
"""

from __future__ import annotations

import math

from ._jit import njit

__all__ = [
    "EV_NONE",
    "EV_HEEL",
    "EV_HIP",
    "NEWTON_MAX",
    "secant_start",
    "newton_update",
    "refine_from",
    "event_begin",
    "event_prepare",
    "event_scan",
    "event_outcome",
    "locate_heelstrike",
]

# What locate_heelstrike found on the step.
EV_NONE = 0  # nothing: the step is taken whole
EV_HEEL = 1  # an admissible heelstrike
EV_HIP = 2  # the hip reached the ground first

NEWTON_MAX = 50  # iterations of the root refinement (it converges in a handful)


@njit(cache=True, nogil=True, inline="always")
def _poly(c, n, tau):
    acc = c[n]
    for k in range(n - 1, -1, -1):
        acc = acc * tau + c[k]
    return acc


@njit(cache=True, nogil=True, inline="always")
def _poly2(c, n, tau):
    # Value and derivative in one Horner pass.
    p = c[n]
    dp = 0.0
    for k in range(n - 1, -1, -1):
        dp = dp * tau + p
        p = p * tau + c[k]
    return p, dp


@njit(cache=True, nogil=True, inline="always")
def _dpoly(c, n, tau):
    acc = n * c[n]
    for k in range(n - 1, 0, -1):
        acc = acc * tau + k * c[k]
    return acc


@njit(cache=True, nogil=True, inline="always")
def _poly_dpoly(c, n, tau):
    # _poly and _dpoly in one pass: the two Horner chains interleaved (each as in its own function)
    p = c[n]
    d = n * c[n]
    for k in range(n - 1, 0, -1):
        p = p * tau + c[k]
        d = d * tau + k * c[k]
    return p * tau + c[0], d


@njit(cache=True, nogil=True, inline="always")
def _d2poly(c, n, tau):
    acc = n * (n - 1) * c[n]
    for k in range(n - 1, 1, -1):
        acc = acc * tau + k * (k - 1) * c[k]
    return acc


@njit(cache=True, nogil=True, inline="always")
def secant_start(lo, hi, flo, fhi):
    """First iterate of :func:`_refine_root`: the secant through ``(lo, flo)`` and ``(hi, fhi)``."""
    return lo - flo * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)


@njit(cache=True, nogil=True, inline="always")
def newton_update(t, f, df, lo, hi, flo):
    """One step of :func:`_refine_root` from ``t`` with ``f, df`` the polynomial and its derivative
    there: returns ``(done, t_next, lo, hi, flo)`` (``done``: ``t_next`` is the root)."""
    if f == 0.0:
        return True, t, lo, hi, flo
    if (f > 0.0) == (flo > 0.0):
        lo = t
        flo = f
    else:
        hi = t
    tn = t - f / df if df != 0.0 else 0.5 * (lo + hi)
    if not (lo <= tn <= hi):
        tn = 0.5 * (lo + hi)
    return abs(tn - t) <= 2e-16 * max(1.0, abs(t)), tn, lo, hi, flo


@njit(cache=True, nogil=True)
def refine_from(c, n, lo, hi, flo, fhi):
    """Root of the polynomial ``c`` (degree ``n``) in ``[lo, hi]``, where it takes the values ``flo``
    and ``fhi`` of opposite signs: Newton from the secant estimate, kept inside the bracket, bisection
    when it leaves it, to machine precision (at most 50 iterations)."""
    t = secant_start(lo, hi, flo, fhi)
    for _ in range(NEWTON_MAX):
        f, df = _poly2(c, n, t)
        done, t, lo, hi, flo = newton_update(t, f, df, lo, hi, flo)
        if done:
            return t
    return t


@njit(cache=True, nogil=True)
def _refine_root(c, n, lo, hi, flo):
    """:func:`refine_from` with the value at ``hi`` evaluated here."""
    return refine_from(c, n, lo, hi, flo, _poly(c, n, hi))


@njit(cache=True, nogil=True)
def _extremum(c, n, lo, hi, dlo):
    """Zero of the derivative of the polynomial ``c`` in ``[lo, hi]`` (``c'(lo) = dlo`` and
    ``c'(hi)`` differ in sign), by safeguarded Newton on ``c'``."""
    t = 0.5 * (lo + hi)
    for _ in range(50):
        d = _dpoly(c, n, t)
        if d == 0.0:
            return t
        if (d > 0.0) == (dlo > 0.0):
            lo = t
            dlo = d
        else:
            hi = t
        d2 = _d2poly(c, n, t)
        tn = t - d / d2 if d2 != 0.0 else 0.5 * (lo + hi)
        if not (lo <= tn <= hi):
            tn = 0.5 * (lo + hi)
        if abs(tn - t) <= 1e-15 * max(1.0, abs(t)):
            return tn
        t = tn
    return t


@njit(cache=True, nogil=True, inline="always")
def event_begin(X, x, gamma):
    """First phase of :func:`locate_heelstrike`: shifts ``X[0]`` by ``gamma`` (``X`` becomes the
    polynomial of ``theta1``) and returns ``theta1`` at the step's start. Where that is ``>= 0`` the
    admissible part of the step starts at the root of ``X`` in ``[0, h]``, else at 0."""
    X[0] += gamma
    return x + gamma


@njit(cache=True, nogil=True, inline="always")
def event_prepare(X, Y, G, n, h, a, th_start, th_end, gamma):
    """Second phase: the time ``b`` the hip reaches the ground (``h`` if it does not on this step),
    ``X`` shifted back, ``G`` the polynomial of ``g = 2 theta1 - theta2``. Returns
    ``(hip, b, slope, g_err)``: whether the hip reaches the ground, ``b``, a bound on ``|g'|`` over
    the step and one on the rounding error of ``g``."""
    half_pi = 0.5 * math.pi
    b = h
    hip = th_end <= -half_pi
    if hip:
        X[0] += half_pi
        b = _refine_root(X, n, a, h, th_start + half_pi)
        X[0] -= half_pi
    X[0] -= gamma
    for k in range(n + 1):
        G[k] = 2.0 * X[k] - Y[k]
    G[0] += 2.0 * gamma
    # |g'| <= slope on [0, h], and |g| is known to about g_err: no sign change of g can lie
    # within (|g(ta)| - g_err) / slope of a node ta, so such stretches need no nodes.
    slope = 0.0
    g_err = abs(G[0])
    hk = 1.0
    for k in range(1, n + 1):
        slope += k * abs(G[k]) * hk
        hk *= h
        g_err += abs(G[k]) * hk
    g_err *= 8e-16
    return hip, b, slope, g_err


@njit(cache=True, nogil=True, inline="always")
def event_scan(G, n, a, b, dt_scan, slope, g_err, touched):
    """Third phase: scan ``g`` on ``[a, b]`` for its first downward zero (a graze included).
    Returns ``(found, lo, hi, flo, fhi, touched)``: the bracket of that zero and ``g`` at its ends
    (exactly the values :func:`_refine_root` would compute), or ``found = False``."""
    ta = a
    if ta == 0.0 and G[0] != 0.0 and G[1] != 0.0 and math.isfinite(slope) and math.isfinite(g_err):
        # Horner's scheme at 0 returns the first two coefficients exactly when they are not zero
        # (whose sign it could flip) and none is infinite (0 * inf): the value _poly2 would give.
        ga, dga = G[0], G[1]
    else:
        ga, dga = _poly2(G, n, ta)
    while ta < b:
        skip = (abs(ga) - g_err) / slope if slope > 0.0 else b - ta
        if skip > dt_scan:
            if ta + skip >= b:
                break
            ta += skip
            ga, dga = _poly2(G, n, ta)
            continue
        # Near a sign change: sub-intervals of at most dt_scan, each checked for a sign change
        # of g and, where g' changes sign inside, for an extremum (a graze).
        tb = min(ta + dt_scan, b)
        gb, dgb = _poly2(G, n, tb)
        if ga > 0.0 and gb <= 0.0:
            return True, ta, tb, ga, gb, touched
        if ga <= 0.0 and gb > 0.0:
            touched = True
        elif dga * dgb < 0.0:
            te = _extremum(G, n, ta, tb, dga)
            ge = _poly(G, n, te)
            if ga > 0.0 and ge <= 0.0:
                return True, ta, te, ga, ge, touched
            if ga <= 0.0 and ge > 0.0:
                return True, te, tb, ge, gb, True
        ta = tb
        ga = gb
        dga = dgb
    return False, 0.0, 0.0, 0.0, 0.0, touched


@njit(cache=True, nogil=True, inline="always")
def event_outcome(root, hip, b):
    """Last phase: ``(event, tau)`` from the refined root (negative: none) and the hip's time."""
    if root >= 0.0:
        return EV_HEEL, root
    if hip:
        return EV_HIP, b
    return EV_NONE, 0.0


@njit(cache=True, nogil=True, inline="always")
def locate_heelstrike(X, Y, G, n, h, x, gamma, th_end, dt_scan, touched):
    """The first admissible heelstrike on a step of length ``h`` that ends below ``theta1 = 0``.

    ``X``, ``Y``: the step's position polynomials (degree ``n``, in the time since the step's start)
    of ``theta1 - gamma`` and ``theta2``; ``x``: ``theta1 - gamma`` at the step's start; ``th_end``:
    ``theta1`` at its end (< 0); ``G``: scratch for the polynomial of ``g = 2 theta1 - theta2``;
    ``touched``: whether the swing foot has touched the slope moving away earlier in this stride.
    ``X[0]`` is shifted and shifted back in place (which can change its last bit, as the single-point
    kernel always did: the callers evaluate ``X`` after this call).

    Returns ``(event, tau, touched)``: ``EV_HEEL`` and the heelstrike's time ``tau`` in ``[0, h]``;
    ``EV_HIP`` and the time the hip reached the ground (no heelstrike before); ``EV_NONE`` (tau 0)
    when the step holds neither; ``touched`` updated. The phases (``event_begin``, a root of ``X``,
    ``event_prepare``, ``event_scan``, a root of ``G``, ``event_outcome``) are separate functions so
    that the lane engine can run the two root refinements of many points at once.
    """
    th_start = event_begin(X, x, gamma)
    a = _refine_root(X, n, 0.0, h, th_start) if th_start >= 0.0 else 0.0
    hip, b, slope, g_err = event_prepare(X, Y, G, n, h, a, th_start, th_end, gamma)
    found, lo, hi, flo, fhi, touched = event_scan(G, n, a, b, dt_scan, slope, g_err, touched)
    root = refine_from(G, n, lo, hi, flo, fhi) if found else -1.0
    ev, tau = event_outcome(root, hip, b)
    return ev, tau, touched
