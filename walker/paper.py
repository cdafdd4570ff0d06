"""Reference values taken from the paper (Obayashi, Aoi, Tsuchiya, Kokubu), in one place.

Windows are ``((x_low, x_high), (y_low, y_high))`` in the frame named (:mod:`walker.frames`): the axes
of the paper's figures. The pipeline's grid defaults and the tests read them from here.
"""

from __future__ import annotations

__all__ = ["ROTATED_WINDOW", "SECTION_WINDOW", "GAMMA_MAIN"]

ROTATED_WINDOW = ((-0.04, 0.02), (0.2, 1.0))  # Figs. 5B, 6, 8, 13: u x v
SECTION_WINDOW = ((0.1, 1.0), (-1.0, -0.1))  # Fig. 5A: theta1 x theta1'
GAMMA_MAIN = 0.011  # the slope of Figs. 3-7 and 9-12
