"""The figures' style: axis labels of each frame, legend labels, colours and marker sizes.

One source for each: every figure that draws D, B, S^-n(D), W^cs or the attractor takes its colour,
label and marker size from here, so that the same set looks the same in every figure.
"""

from __future__ import annotations

AXIS_LABELS = {
    "section": (r"$\theta_1$", r"$\dot\theta_1$"),
    "rotated": (r"$\theta_1+\dot\theta_1$", r"$\theta_1-\dot\theta_1$"),
    "heelstrike": (r"$\theta_1^-$", r"$\dot\theta_1^-$"),
}

LABEL_D = r"$D$"
LABEL_B = r"$B$"
LABEL_WCS = r"$W^{cs}\cap T(H)$"
LABEL_ATTRACTOR = "attractor"


def label_preimage(n: int) -> str:
    """Legend label of ``S^-n(D)``."""
    return rf"$S^{{-{n}}}(D)$"


COLOR_D = "#f6b3b3"  # light red
COLOR_B = "#9b0d0d"  # dark red
COLOR_S = {1: "#f39c32", 2: "#2b5fb4", 7: "#5b2a86"}  # orange, blue, purple
COLOR_S_OTHER = "#555555"  # an S^-n(D) of another n
COLOR_WCS = "#1a9b3a"  # green
COLOR_ATTRACTOR = "black"
COLOR_BOX = "#1f3fbf"
COLOR_CONTACT = "red"  # Fig. 13's arrow, inset frame and the point found outside B

# Attractor dots (scatter sizes, points^2) and their opacity: a periodic orbit's few points large, a
# chaotic attractor's thousands fine and translucent so that B stays visible under them.
ATTRACTOR_PERIODIC = (28.0, 1.0)
ATTRACTOR_CHAOTIC = (0.25, 0.15)
PERIODIC_MAX_POINTS = 32  # an attractor with at most this many distinct points is drawn as periodic
