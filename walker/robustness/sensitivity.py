"""The gait sensitivity norm (Hobbelen & Wisse, "A disturbance rejection measure for limit cycle
walkers: the gait sensitivity norm", IEEE Trans. Robotics 23(6), 1213-1224, 2007).

Disturbance: start on the gait's point ``x_0 = x*``; step 0 is taken on the slope ``gamma + dgamma``,
every later step on ``gamma``; the state on T(H) is carried unchanged from one slope to the next
(the rough-terrain convention ``x_{n+1} = S(x_n; gamma_n)``; a push-off feedback keeps its target
energy, that of the undisturbed gait, and measures against the slope of each step). Gait indicators:
the duration ``tau_n`` of step n and the stance angle ``theta1`` of ``x_{n+1}``, n = 0, 1, 2, ...;

    GSN = sqrt( sum_n (d tau_n / d dgamma)^2 + (d theta1(x_{n+1}) / d dgamma)^2 )   at dgamma -> 0.

**From the linearized step map.** With ``J_n`` the Jacobian of S at the n-th point of the gait (from
the variational equations, :func:`walker.stride_jacobian`), ``s = dS/dgamma`` and ``dtau/dgamma`` at
``x*`` and ``g_n = grad tau`` at the n-th point (central differences, Richardson-extrapolated): the
deviation ``e_1 = s``, ``e_{n+1} = J_n e_n``; ``d tau_0 = dtau/dgamma``, ``d tau_n = g_n . e_n``
(n >= 1), ``d theta1(x_{n+1}) = e_{n+1}[0]``. A period-p gait is disturbed at its point ``points[0]``.

**Check.** The disturbed walk simulated at ``dgamma = +-h`` and central differences of its indicators
(``fd_*``): the two agree to about ``h^2`` and the integrator's error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..stride import _settings, kernel_model
from ..stride_kernels import stride_points

__all__ = ["GaitSensitivity", "gait_sensitivity_norm", "linear_gsn"]


@dataclass(frozen=True)
class GaitSensitivity:
    """``norm``: the GSN (units: the indicators' per rad of slope: sqrt(l/g) per rad for the step
    times, rad per rad for the angles, summed in quadrature); ``dtau``, ``dtheta1`` (``(n_steps,)``):
    the per-step sensitivities ``d tau_n / d dgamma`` and ``d theta1(x_{n+1}) / d dgamma``; ``point``:
    the gait's point; ``period``; ``multipliers`` of the gait; ``stable``; ``fd_norm``, ``fd_dtau``,
    ``fd_dtheta1``: the same from the simulated walk; ``fd_step``: its ``h`` (rad)."""

    norm: float
    dtau: np.ndarray
    dtheta1: np.ndarray
    point: np.ndarray
    period: int
    multipliers: np.ndarray
    stable: bool
    fd_norm: float
    fd_dtau: np.ndarray
    fd_dtheta1: np.ndarray
    fd_step: float


def linear_gsn(jacobians, s, dtau_dgamma, grad_tau, n_steps):
    """``(norm, dtau, dtheta1)`` of the linearized map (module docstring): ``jacobians`` ``(p, 2,
    2)`` along the gait, ``s`` the state's derivative after step 0 (``(2,)``), ``dtau_dgamma`` the
    step time's, ``grad_tau`` ``(p, 2)``; ``n_steps`` indicators of each kind."""
    p = len(jacobians)
    e = np.asarray(s, dtype=float).copy()
    dtau = np.empty(n_steps)
    dth = np.empty(n_steps)
    dtau[0] = dtau_dgamma
    dth[0] = e[0]
    for n in range(1, n_steps):
        dtau[n] = float(np.dot(grad_tau[n % p], e))
        e = jacobians[n % p] @ e
        dth[n] = e[0]
    return float(math.sqrt(np.sum(dtau**2) + np.sum(dth**2))), dtau, dth


def _strides(z, g, mp, cfg):
    nz, t, fell = stride_points(z, g, mp, cfg)
    if np.any(fell != 0):
        raise ValueError("the walker fell within the finite-difference steps of the gait sensitivity")
    return nz, t


def _richardson(f, h):
    d1 = (f(h) - f(-h)) / (2 * h)
    d2 = (f(h / 2) - f(-h / 2)) / h
    return (4 * d2 - d1) / 3


def gait_sensitivity_norm(
    gamma, *, model=None, n_steps=60, point=None, period=1, fd_step=1e-5, settings=None
):
    """The gait sensitivity norm (module docstring) of the period-``period`` gait at slope ``gamma``
    (``point``: a point of it, else :func:`walker.periodic_orbit`'s default). ``n_steps``: indicators
    of each kind summed (they decay with the gait's multipliers; an unstable gait has no GSN: its
    sums grow with ``n_steps``, ``stable`` is False). Returns :class:`GaitSensitivity`."""
    from ..orbits import periodic_orbit
    from ..variational import stride_jacobian

    s = _settings(settings, None)
    model, gamma, mp = kernel_model(model, gamma, s)
    n_steps = _checks.integer("n_steps", n_steps, 1, 100_000)
    fd_step = _checks.positive("fd_step", fd_step, 1e-2)
    orb = periodic_orbit(gamma, period, point, settings=settings, model=model)
    pts = orb.points
    cfg = s.args()
    jac = np.empty((orb.period, 2, 2))
    grad = np.empty((orb.period, 2))
    for k, z in enumerate(pts):
        jac[k] = stride_jacobian(z[0], z[1], gamma, settings=settings, model=model)[4]
        for i in range(2):
            e = np.zeros(2)
            e[i] = 1.0

            def tau(h, z=z, e=e):
                return _strides(z + h * e, gamma, mp, cfg)[1][0]

            grad[k, i] = _richardson(tau, 1e-6)
    x0 = pts[0]

    def step0(h):
        nz, t = _strides(x0, gamma + h, mp, cfg)
        return np.array([nz[0, 0], nz[0, 1], t[0]])

    d = _richardson(step0, 1e-6)
    norm, dtau, dth = linear_gsn(jac, d[:2], d[2], grad, n_steps)

    def walk(h):
        taus, ths = np.empty(n_steps), np.empty(n_steps)
        z, t = _strides(x0, gamma + h, mp, cfg)
        taus[0], ths[0] = t[0], z[0, 0]
        for n in range(1, n_steps):
            z, t = _strides(z[0], gamma, mp, cfg)
            taus[n], ths[n] = t[0], z[0, 0]
        return taus, ths

    (tp, hp), (tm, hm) = walk(fd_step), walk(-fd_step)
    fd_tau, fd_th = (tp - tm) / (2 * fd_step), (hp - hm) / (2 * fd_step)
    fd_norm = float(math.sqrt(np.sum(fd_tau**2) + np.sum(fd_th**2)))
    return GaitSensitivity(
        norm,
        dtau,
        dth,
        x0.copy(),
        orb.period,
        orb.multipliers,
        orb.stable,
        fd_norm,
        fd_tau,
        fd_th,
        float(fd_step),
    )
