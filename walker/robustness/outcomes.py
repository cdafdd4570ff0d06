"""Three outcomes of a start on T(H): it keeps walking (B), falls forward, or falls backward.

The step counts record the cause of the last fall (``walker.FALL_CAUSES``): the hip reaching the
ground (with or without a contact moving away) is a forward fall; the stance leg turning back before
the upright position is a backward fall. A step that times out near the saddle (the stance leg stuck
on W^s within rounding) has not passed the upright position: counted backward. A start not on T(H)
is no outcome (``OUTCOME_NONE``).
"""

from __future__ import annotations

import numpy as np

from .. import _checks
from ..integrate import FALL_BACKWARD, FALL_CONTACT_AWAY, FALL_HIP_GROUND, FALL_INVALID, FALL_TIMEOUT

__all__ = [
    "OUTCOME_WALKS",
    "OUTCOME_FORWARD",
    "OUTCOME_BACKWARD",
    "OUTCOME_NONE",
    "OUTCOMES",
    "outcome_labels",
    "outcome_shares",
]

OUTCOMES = {
    (OUTCOME_WALKS := 0): "keeps walking (B)",
    (OUTCOME_FORWARD := 1): "falls forward",
    (OUTCOME_BACKWARD := 2): "falls backward",
}
OUTCOME_NONE = -1


def outcome_labels(steps, fall, n_max) -> np.ndarray:
    """The outcome (int8: ``OUTCOME_WALKS``, ``OUTCOME_FORWARD``, ``OUTCOME_BACKWARD``, or
    ``OUTCOME_NONE`` for a start not on T(H)) of each start, from its step count and fall cause (the
    arrays of ``walker.count_steps``; ``n_max`` its cap: ``steps >= n_max`` is B)."""
    n_max = _checks.n_max(n_max)
    steps = np.asarray(steps)
    fall = np.asarray(fall)
    if steps.shape != fall.shape or steps.dtype.kind not in "iu" or fall.dtype.kind not in "iu":
        raise ValueError(
            f"steps and fall must be integer arrays of one shape, got {_checks.describe(steps)} and "
            f"{_checks.describe(fall)}"
        )
    out = np.full(steps.shape, OUTCOME_BACKWARD, dtype=np.int8)
    out[np.isin(fall, (FALL_HIP_GROUND, FALL_CONTACT_AWAY))] = OUTCOME_FORWARD
    out[np.isin(fall, (FALL_BACKWARD, FALL_TIMEOUT))] = OUTCOME_BACKWARD
    out[fall == FALL_INVALID] = OUTCOME_NONE
    out[steps >= n_max] = OUTCOME_WALKS
    return out


def outcome_shares(labels) -> dict:
    """``{outcome name: share}`` of the starts with an outcome (shares of the grid's points)."""
    labels = np.asarray(labels)
    valid = labels != OUTCOME_NONE
    n = max(int(valid.sum()), 1)
    return {name: float(np.count_nonzero(labels == code)) / n for code, name in OUTCOMES.items()}
