"""Shared fixtures for the walker tests: reproducible random points of the figure windows."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

# tests/reference.py is imported as a plain module by the test files, whatever pytest's import mode.
sys.path.insert(0, os.path.dirname(__file__))

import walker  # noqa: E402
from walker.paper import GAMMA_MAIN, ROTATED_WINDOW  # noqa: E402

# The rotated figure window of the paper (u = theta1 + theta1', v = theta1 - theta1').
U_RANGE, V_RANGE = ROTATED_WINDOW
GAMMA = GAMMA_MAIN


def window_sample(n, seed):
    """``n`` uniform random points of the rotated window as ``(theta1, theta1')`` arrays (fixed
    seeds, so a failure reproduces)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(*U_RANGE, n)
    v = rng.uniform(*V_RANGE, n)
    return walker.from_rotated(u, v)


@pytest.fixture(scope="session")
def window80():
    """80 random window points (seed 2024), shared by the reference-comparison tests."""
    return window_sample(80, 2024)
