"""The two coordinate frames of T(H) used by the paper's figures (numpy only, no kernels).

A point of T(H) is fixed by ``(theta1, theta1')`` (rad, rad per unit of sqrt(l/g)):

- ``section``: ``x = theta1``, ``y = theta1'`` (paper Fig. 5A);
- ``rotated``: ``x = u = theta1 + theta1'``, ``y = v = theta1 - theta1'`` (Figs. 5B, 6-8, 13).

This module is the one definition of the rotated frame; the figures import it (and nothing else of
walker), so it imports nothing but numpy.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FRAMES", "check_frame", "to_rotated", "from_rotated", "to_frame", "from_frame"]

FRAMES = ("rotated", "section")


def to_rotated(theta1, dtheta1):
    """Rotated figure frame of the paper: returns ``(u, v) = (theta1 + theta1', theta1 - theta1')``."""
    theta1 = np.asarray(theta1, dtype=float)
    dtheta1 = np.asarray(dtheta1, dtype=float)
    return theta1 + dtheta1, theta1 - dtheta1


def from_rotated(u, v):
    """Inverse of :func:`to_rotated`: returns ``(theta1, theta1') = ((u + v)/2, (u - v)/2)``."""
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    return 0.5 * (u + v), 0.5 * (u - v)


def check_frame(frame: str) -> None:
    """``ValueError`` unless ``frame`` is one of :data:`FRAMES`."""
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")


def to_frame(theta1, dtheta1, frame: str):
    """Section coordinates ``(theta1, theta1')`` as ``(x, y)`` of ``frame`` (float arrays)."""
    check_frame(frame)
    if frame == "rotated":
        return to_rotated(theta1, dtheta1)
    return np.asarray(theta1, dtype=float), np.asarray(dtheta1, dtype=float)


def from_frame(x, y, frame: str):
    """``(x, y)`` of ``frame`` as section coordinates ``(theta1, theta1')`` (inverse of :func:`to_frame`)."""
    check_frame(frame)
    if frame == "rotated":
        return from_rotated(x, y)
    return np.asarray(x, dtype=float), np.asarray(y, dtype=float)
