"""The paper's model: the simplest walking model (Garcia et al. 1998, mass ratio beta -> 0), passive.

Swing (paper eqs. 1-2)::

    theta1'' = sin(theta1 - gamma)
    theta2'' = sin(theta1 - gamma) + (theta1'^2 - cos(theta1 - gamma)) sin theta2

Heelstrike H: ``2 theta1 - theta2 = 0``, ``theta1 < 0``, ``2 theta1' - theta2' < 0``; jump T (eq. 6):
``theta1+ = -theta1-``, ``theta1'+ = cos(2 theta1-) theta1'-``, ``theta2+ = 2 theta1+``,
``theta2'+ = (1 - cos 2 theta1-) theta1'+``. No parameters; slopes ``gamma`` in (0, 0.1) rad.

Its equations are those of :mod:`walker.models.controlled` with every parameter zero, which the
kernels evaluate to the same floating-point values as the paper model's own expressions, bit for bit
(the extra terms are exact zeros: tests/test_models.py).
"""

from __future__ import annotations

from .base import Model

__all__ = ["NAME", "PARAMETERS", "simplest"]

NAME = "simplest"
PARAMETERS = ()


def simplest() -> Model:
    """The paper's passive walker (no parameters)."""
    return Model(NAME, (), PARAMETERS, slope_open_below=True)
