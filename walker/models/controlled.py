"""The controlled walker: the simplest walking model with a hip spring, a push-off, and step-to-step
feedback on the push-off.

Swing, with a hip spring of stiffness ``k >= 0`` between the legs (torque ``-k theta2`` on the swing
leg)::

    theta1'' = sin(theta1 - gamma)
    theta2'' = sin(theta1 - gamma) + (theta1'^2 - cos(theta1 - gamma)) sin theta2 - k theta2

Heelstrike H as in the paper. Jump with a push-off impulse ``P >= 0`` along the trailing leg just
before heelstrike (Kuo 2002, "Energetics of actively powered locomotion using the simplest walking
model", J. Biomech. Eng. 124)::

    theta1+ = -theta1-,  theta1'+ = cos(2 theta1-) theta1'- + P sin(2 theta1-),
    theta2+ = 2 theta1+,  theta2'+ = (1 - cos 2 theta1-) theta1'+

Step-to-step feedback, gain ``kappa >= 0``: the push-off of heelstrike n is
``P_n = max(0, P + kappa (E* - E_n))``, ``E_n = theta1'^2/2 + cos(theta1 - gamma)`` the stance
energy just before heelstrike n and ``E*`` that of the period-1 gait of ``(gamma, k, P)`` without
feedback (:mod:`walker.feedback`), so the feedback keeps that gait and changes only what happens off
it. On rough ground ``E_n`` is measured against the slope of step n. ``k = P = kappa = 0`` is the
paper's model exactly.

The stance equation is the paper's: the saddle, its stable manifold W^s (``walker.model.wcs``) and
the exact backward-fall test carry over; a point of T(H) is still fixed by ``(theta1, theta1')``
(``theta2 = 2 theta1``, ``theta2' = (1 - cos 2 theta1) theta1'``). Slopes ``gamma`` in [0, 0.1) rad:
with ``P > 0`` it walks on level ground, where a period-1 gait satisfies
``P = theta1'- tan theta1-`` at heelstrike (both pre-impact factors negative: ``P = |theta1'-| tan|theta1-|``;
the push-off restores the speed the collision takes).
"""

from __future__ import annotations

import math

from .base import Model, Parameter

__all__ = ["NAME", "PARAMETERS", "controlled"]

NAME = "controlled"
PARAMETERS = (
    Parameter(
        "hip_stiffness",
        "1 (torque per rad, in units of m l g)",
        0.0,
        10.0,
        0.0,
        "stiffness k of the hip spring: torque -k theta2 on the swing leg",
    ),
    Parameter(
        "push_off",
        "rad per sqrt(l/g) (an impulse per unit m l)",
        0.0,
        0.5,
        0.0,
        "push-off impulse P along the trailing leg, just before heelstrike",
    ),
    Parameter(
        "push_off_gain",
        "1 per unit of energy (m g l)",
        0.0,
        math.inf,
        0.0,
        "gain kappa of the step-to-step feedback P_n = max(0, P + kappa (E* - E_n))",
    ),
)


def controlled(hip_stiffness=0.0, push_off=0.0, push_off_gain=0.0) -> Model:
    """The controlled walker with hip spring ``hip_stiffness`` (k), push-off ``push_off`` (P) and
    feedback gain ``push_off_gain`` (kappa); each checked against its range (one-line ValueError)."""
    vals = tuple(
        p.check(NAME, v) for p, v in zip(PARAMETERS, (hip_stiffness, push_off, push_off_gain), strict=True)
    )
    return Model(NAME, vals, PARAMETERS, slope_open_below=False)
