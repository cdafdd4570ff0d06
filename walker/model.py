"""The simplest walking model (Garcia et al. 1998, beta = m/M -> 0).

State order everywhere: ``(theta1, dtheta1, theta2, dtheta2)``; angles in radians, time in units of
sqrt(l/g). ``theta1`` is the stance-leg angle from the slope normal, ``theta2`` the angle between the
legs, ``gamma`` the slope angle.

Equations of motion (paper eqs. 1-2, solved for the accelerations)::

    theta1'' = sin(theta1 - gamma)
    theta2'' = sin(theta1 - gamma) + theta1'^2 sin(theta2) - cos(theta1 - gamma) sin(theta2)

Heelstrike section H (eqs. 3-5): ``2 theta1 - theta2 = 0``, ``theta1 < 0``, ``2 theta1' - theta2' < 0``.
Jump T (eq. 6): ``(theta1, theta1', ., .) -> (-theta1, c theta1', -2 theta1, c (1 - c) theta1')`` with
``c = cos(2 theta1)``. A point of T(H) is fixed by ``(theta1, theta1')``: ``theta2 = 2 theta1`` and
``theta2' = (1 - cos(2 theta1)) theta1'``.

The stance equation is an inverted pendulum with energy ``E = theta1'^2/2 + cos(theta1 - gamma)``,
conserved during a step; the upright saddle ``(gamma, 0)`` has ``E = 1`` and its stable manifold
(the separatrix W^s, so W^cs = W^s x R^2) is exactly ``theta1' = -2 sin((theta1 - gamma)/2)``.

The scalar functions are numba-compiled, usable from other kernels and from Python; :func:`wcs`,
:func:`wcu` and :func:`jump_points` take arrays. The frames live in :mod:`walker.frames`.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .frames import from_rotated, to_rotated
from .models import equations as _eq
from .models.equations import section_state, stance_energy

__all__ = [
    "rhs",
    "jump",
    "section_state",
    "stance_energy",
    "energy_excess",
    "wcs",
    "wcu",
    "contact_gap",
    "contact_rate",
    "to_rotated",
    "from_rotated",
    "jump_points",
]


# The paper's model through the models' equations (walker.models.equations), kernel parameters 0.
_PAPER = (0.0, 0.0, 0.0, 0.0)


@njit(cache=True, nogil=True)
def rhs(theta1, dtheta1, theta2, dtheta2, gamma):
    """Time derivative of the state: returns ``(dtheta1, ddtheta1, dtheta2, ddtheta2)``."""
    return _eq.rhs(theta1, dtheta1, theta2, dtheta2, gamma, _PAPER)


@njit(cache=True, nogil=True)
def jump(theta1, dtheta1):
    """Jump map T at heelstrike (paper eq. 6).

    Takes the pre-impact stance angle and rate ``(theta1-, theta1'-)`` (theta2 and theta2' do not
    enter) and returns the post-impact state ``(theta1+, theta1'+, theta2+, theta2'+)`` on T(H).
    """
    return _eq.impact(theta1, dtheta1, 0.0, _PAPER)


@njit(cache=True, nogil=True)
def energy_excess(theta1, dtheta1, gamma):
    """``E - 1`` computed without cancellation: ``theta1'^2/2 - 2 sin^2((theta1 - gamma)/2)``."""
    s = math.sin(0.5 * (theta1 - gamma))
    return 0.5 * dtheta1 * dtheta1 - 2.0 * s * s


def wcs(theta1, gamma):
    """theta1' on the stable manifold of the saddle (W^cs cap T(H)): ``-2 sin((theta1 - gamma)/2)``
    (rad per unit of sqrt(l/g); numpy, scalars or arrays).

    Exact for ``|theta1 - gamma| < pi``; on T(H) (theta1 > gamma) it is the separatrix between
    falling backward (below it, |theta1'| smaller) and passing over the upright position.
    """
    return -2.0 * np.sin(0.5 * (np.asarray(theta1, dtype=float) - float(gamma)))


def wcu(theta1, gamma):
    """theta1' on the unstable manifold of the saddle (W^cu): ``+2 sin((theta1 - gamma)/2)``."""
    return 2.0 * np.sin(0.5 * (np.asarray(theta1, dtype=float) - float(gamma)))


@njit(cache=True, nogil=True)
def contact_gap(theta1, theta2):
    """Heelstrike function ``2 theta1 - theta2`` (zero on the contact surface)."""
    return 2.0 * theta1 - theta2


@njit(cache=True, nogil=True)
def contact_rate(dtheta1, dtheta2):
    """Rate of the heelstrike function ``2 theta1' - theta2'`` (negative for an admissible contact)."""
    return 2.0 * dtheta1 - dtheta2


@njit(cache=True, nogil=True)
def _jump_many(theta1, dtheta1, gamma, mp, out1, out2):
    for i in range(theta1.size):
        a, b, _, _ = _eq.impact(theta1[i], dtheta1[i], gamma, mp)
        out1[i] = a
        out2[i] = b


def jump_points(theta1_minus, dtheta1_minus, gamma=None, *, model=None):
    """The jump on arrays: the post-impact ``(theta1+, theta1'+)`` on T(H) of heelstrike points
    ``(theta1-, theta1'-)`` (rad, rad per sqrt(l/g)); arrays broadcast together. ``model``: a
    ``walker.models.Model`` (None: the paper's :func:`jump`, which needs no slope); a model with a
    push-off needs the slope ``gamma`` (rad: its feedback measures the energy against it)."""
    a, b = np.broadcast_arrays(np.asarray(theta1_minus, dtype=float), np.asarray(dtheta1_minus, dtype=float))
    fa, fb = np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel()
    o1, o2 = np.empty(fa.size), np.empty(fa.size)
    if model is None or model.is_passive:
        g, mp = 0.0 if gamma is None else float(gamma), _PAPER
    else:
        if gamma is None:
            raise ValueError(f"jump_points for {model.label()} needs the slope gamma")
        from .stride import kernel_model  # the feedback's target energy is resolved by the drivers

        _, g, mp = kernel_model(model, gamma)
    _jump_many(fa, fb, g, mp, o1, o2)
    return o1.reshape(a.shape), o2.reshape(a.shape)
