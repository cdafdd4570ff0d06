"""The equations of the point-mass-hip walkers (the simplest model and the controlled walker), as the
kernels evaluate them: ONE source for the scalar Taylor kernel (:mod:`walker.integrate`), the lane
engine (:mod:`walker.simd`), the variational kernel (:mod:`walker.variational`) and the jumps of every
stride driver.

Every function takes the kernels' parameter tuple ``mp`` (floats, laid out as
``walker.models.KERNEL_PARAMS``: hip stiffness k, push-off P, feedback gain kappa, target energy E*);
the paper's model is ``mp = (0, 0, 0, 0)``, for which every extra term below is an exact zero (a
product with 0 added, or a branch not taken), so its values are the paper model's, bit for bit.

Coordinates as in the integrator: ``x = theta1 - gamma``, ``v = theta1'``, ``y = theta2``,
``w = theta2'``. The swing equations in the form the recurrence uses::

    x'' = sin x
    y'' = sin x + R sin y - k y,     R = (x')^2 - cos x = 2 E - 3 cos x

(``E`` the stance energy, conserved: the stance equation is the paper's for every model here).
"""

from __future__ import annotations

import math

from .._jit import njit

__all__ = [
    "MP_K",
    "MP_P",
    "MP_KAPPA",
    "MP_E",
    "swing_start",
    "swing_coefficient",
    "tangent_coefficient",
    "push_off",
    "impact",
    "impact_jacobian",
    "section_state",
    "stance_energy",
    "falls_backward",
    "rhs",
]

MP_K, MP_P, MP_KAPPA, MP_E = range(4)
# Fused multiply-adds only, as the recurrences that inline these (walker.integrate._FM).
_FM = {"contract"}


@njit(cache=True, nogil=True, fastmath=_FM, inline="always")
def swing_start(s0, r0, sy0, y0, mp):
    """The degree-2 Taylor coefficients ``(X[2], Y[2])`` of ``x`` and ``y`` (half the accelerations at
    the step's start) from ``sin x0``, ``R0 = v0^2 - cos x0``, ``sin y0`` and ``y0``."""
    return 0.5 * s0, 0.5 * (s0 + r0 * sy0 - mp[MP_K] * y0)


@njit(cache=True, nogil=True, fastmath=_FM, inline="always")
def swing_coefficient(k, sk, ck, syk, qsum, r0, sy0, yk, mp):
    """The coefficients ``(X[k + 2], Y[k + 2])`` of ``x`` and ``y`` from those of degree ``k`` of
    ``sin x`` (``sk``), ``cos x`` (``ck``), ``sin y`` (``syk``), of ``y`` (``yk``), and ``qsum``, the
    sum ``sum_{j=1..k} (j V[j-1]/k... )`` of the Cauchy product of ``cos x`` and ``sin y`` without its
    ``j = k`` term (the integrator's ``q``): ``(k+1)(k+2) Y[k+2] = [sin x + R sin y - k y]_k``."""
    q = r0 * syk - 3.0 * (qsum + ck * sy0)
    inv = 1.0 / ((k + 1) * (k + 2))
    return sk * inv, (sk + q - mp[MP_K] * yk) * inv


@njit(cache=True, nogil=True, fastmath=_FM, inline="always")
def tangent_coefficient(k, ca, q, bk, mp):
    """The coefficients ``(A[k + 2], B[k + 2])`` of a tangent vector ``(a, b)`` of ``(x, y)`` from the
    degree-``k`` coefficients of ``cos(x) a`` (``ca``), of ``dR sin y + R cos(y) b`` (``q``) and of
    ``b`` (``bk``): the variational equations ``a'' = cos(x) a``, ``b'' = cos(x) a + dR sin y +
    R cos(y) b - k b``."""
    inv = 1.0 / ((k + 1) * (k + 2))
    return ca * inv, (ca + q - mp[MP_K] * bk) * inv


@njit(cache=True, nogil=True)
def stance_energy(theta1, dtheta1, gamma):
    """Stance-leg energy ``E = theta1'^2/2 + cos(theta1 - gamma)`` (units m g l; the saddle's: 1)."""
    return 0.5 * dtheta1 * dtheta1 + math.cos(theta1 - gamma)


@njit(cache=True, nogil=True, inline="always")
def push_off(theta1, dtheta1, gamma, mp):
    """The push-off impulse (rad per sqrt(l/g)) of a heelstrike at the pre-impact ``(theta1-,
    theta1'-)`` on slope ``gamma``: ``P`` without feedback, ``max(0, P + kappa (E* - E))`` with it."""
    p = mp[MP_P]
    if mp[MP_KAPPA] != 0.0:
        p = max(0.0, p + mp[MP_KAPPA] * (mp[MP_E] - stance_energy(theta1, dtheta1, gamma)))
    return p


@njit(cache=True, nogil=True, inline="always")
def impact(theta1, dtheta1, gamma, mp):
    """The jump at heelstrike with the push-off: the post-impact state ``(theta1+, theta1'+, theta2+,
    theta2'+)`` on T(H) of the pre-impact ``(theta1-, theta1'-)`` (theta2, theta2' do not enter)."""
    c = math.cos(2.0 * theta1)
    d1 = dtheta1 * c
    p = push_off(theta1, dtheta1, gamma, mp)
    if p != 0.0:
        d1 = d1 + p * math.sin(2.0 * theta1)
    return -theta1, d1, -2.0 * theta1, d1 * (1.0 - c)


@njit(cache=True, nogil=True, inline="always")
def impact_jacobian(theta1, dtheta1, gamma, mp):
    """``d(theta1+, theta1'+) / d(theta1-, theta1'-)`` of :func:`impact`: ``(j11, j12, j21, j22)``."""
    s = math.sin(2.0 * theta1)
    c = math.cos(2.0 * theta1)
    j21 = -2.0 * s * dtheta1
    j22 = c
    p = push_off(theta1, dtheta1, gamma, mp)
    if p != 0.0:
        j21 = j21 + 2.0 * p * c
        if mp[MP_KAPPA] != 0.0 and p > 0.0:
            # dE/dtheta1 = -sin(theta1 - gamma), dE/dtheta1' = theta1'
            j21 = j21 + s * mp[MP_KAPPA] * math.sin(theta1 - gamma)
            j22 = j22 - s * mp[MP_KAPPA] * dtheta1
    return -1.0, 0.0, j21, j22


@njit(cache=True, nogil=True)
def section_state(theta1, dtheta1):
    """Full state of the point ``(theta1, theta1')`` of T(H): ``(theta1, theta1', 2 theta1, w)``
    with ``w = (1 - cos 2 theta1) theta1'`` (every model here: the jump sets theta2 and theta2')."""
    return theta1, dtheta1, 2.0 * theta1, (1.0 - math.cos(2.0 * theta1)) * dtheta1


@njit(cache=True, nogil=True)
def falls_backward(theta1, dtheta1, gamma):
    """True when the stance leg, started at ``(theta1, theta1')``, never passes the upright position
    forward: it turns back before the saddle (E < 1 on the far side) or moves backward over it.

    Decided exactly from the conserved stance energy, without integration (the stance equation is
    the same for every model here). Points exactly on the separatrix (E = 1) converge to the saddle
    and are not counted here (they time out)."""
    x = theta1 - gamma
    # sign(E - 1) = sign(|v| - 2 sin(|x|/2)) without cancellation
    gap = abs(dtheta1) - 2.0 * math.sin(0.5 * abs(x))
    if x > 0.0:
        return dtheta1 >= 0.0 or gap < 0.0
    return dtheta1 > 0.0 and gap > 0.0


@njit(cache=True, nogil=True)
def rhs(theta1, dtheta1, theta2, dtheta2, gamma, mp):
    """Time derivative of the state: ``(theta1', theta1'', theta2', theta2'')``."""
    s = math.sin(theta1 - gamma)
    c = math.cos(theta1 - gamma)
    s2 = math.sin(theta2)
    return dtheta1, s, dtheta2, s + (dtheta1 * dtheta1 - c) * s2 - mp[MP_K] * theta2
