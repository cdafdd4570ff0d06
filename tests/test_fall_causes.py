"""The table of fall causes (``walker.FALL_CAUSES``): every code in it is produced by a real start,
by each driver (``stride``, ``count_steps`` with both kernels) and by the independent scipy reference
(tests/reference.py) alike, its message holds there, and no other code exists."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import GAMMA
from reference import ref_stride

import walker
from walker import FALL_CAUSES


def _contact_away_start():
    """A start whose walker falls forward after the swing foot touched the slope moving away.

    Just above W^cs the stance leg passes the saddle slowly, for a time growing like -ln(eps) with
    the distance eps below W^cs in theta1', so the swing leg's phase at the end of the passage turns
    with eps: along eps every forward outcome comes up. From theta1 = 1.29 (a large stance angle:
    the swing leg's swing is wide enough to graze the slope) the centre of the longest run of
    FALL_CONTACT_AWAY along eps in [1e-12, 1e-2] is a start well inside that outcome."""
    th = 1.29
    eps = np.logspace(-2, -12, 4001)
    f = walker.stride(np.full(eps.size, th), walker.wcs(th, GAMMA) - eps, GAMMA)[3]
    hit = np.r_[False, f == walker.FALL_CONTACT_AWAY, False].astype(int)
    edges = np.flatnonzero(np.diff(hit))
    starts, ends = edges[::2], edges[1::2]
    assert starts.size, "no FALL_CONTACT_AWAY along the line"
    k = int(np.argmax(ends - starts))
    return th, float(walker.wcs(th, GAMMA) - eps[(starts[k] + ends[k] - 1) // 2])


def _witnesses():
    """code -> (theta1, theta1', t_max or None, why): a start producing each cause."""
    wcs = float(walker.wcs(0.3, GAMMA))
    return {
        walker.FALL_NONE: (0.2, -0.2, None, "a point of the figure window's basin side: one step"),
        walker.FALL_BACKWARD: (0.3, wcs + 1e-3, None, "below W^cs: stance energy below the saddle's"),
        walker.FALL_HIP_GROUND: (0.2, -0.8, None, "fast forward: the hip reaches the ground first"),
        walker.FALL_CONTACT_AWAY: (*_contact_away_start(), None, "slow passage, graze moving away"),
        # 1e-6 above W^cs the passage near the saddle lasts > 10, longer than the step's budget.
        walker.FALL_TIMEOUT: (0.3, wcs - 1e-6, 8.0, "slow passage near the saddle past t_max"),
        walker.FALL_INVALID: (-0.1, -0.2, None, "theta1 <= 0: not a point of T(H)"),
    }


# The FALL_* names walker exports, and code -> name (the parametrize ids)
FALL_NAMES = [n for n in walker.__all__ if n.startswith("FALL_") and n != "FALL_CAUSES"]
NAMES = {getattr(walker, n): n for n in FALL_NAMES}


@pytest.fixture(scope="module")
def witnesses():
    return _witnesses()


def test_the_table_is_every_code_and_names_them():
    """The codes are 0..n-1 (they fit the int8 of the kernels and the store), each with its own
    message, and the ``FALL_*`` names walker exports are exactly the table's codes."""
    assert sorted(FALL_CAUSES) == list(range(len(FALL_CAUSES))) and len(FALL_CAUSES) <= 127
    messages = list(FALL_CAUSES.values())
    assert all(isinstance(m, str) and m.strip() for m in messages) and len(set(messages)) == len(messages)
    assert sorted(getattr(walker, n) for n in FALL_NAMES) == sorted(FALL_CAUSES), NAMES


@pytest.mark.parametrize("code", sorted(FALL_CAUSES), ids=lambda c: NAMES.get(c, str(c)))
def test_every_cause_comes_from_a_real_start(code, witnesses):
    """Walking the table: each code has a start that every driver and the scipy reference answer
    with that code (count_steps takes no step there unless the code is FALL_NONE, which with
    n_max = 1 means the one step was taken), and where its message holds."""
    assert code in witnesses, f"no start produces {code}: {FALL_CAUSES[code]!r}"
    th, dth, t_max, why = witnesses[code]
    kw = {} if t_max is None else {"t_max": t_max}
    got = {"stride": walker.stride(th, dth, GAMMA, **kw)[3], "reference": ref_stride(th, dth, GAMMA, **kw)[3]}
    for kernel in ("lanes", "scalar"):
        steps, _, _, fall = walker.count_steps(np.array([th]), np.array([dth]), GAMMA, 1, kernel=kernel, **kw)
        got[f"count_steps/{kernel}"] = int(fall[0])
        assert steps[0] == (1 if code == walker.FALL_NONE else 0), (kernel, why)
    assert set(got.values()) == {code}, (FALL_CAUSES[code], why, got)
    state, t, _ = walker.heelstrike(th, dth, GAMMA, **kw)
    assert MESSAGE_HOLDS[code](th, dth, state, float(t), t_max), (FALL_CAUSES[code], th, dth, state, t)


def _hip_down(th, dth, s, t, t_max):
    return abs(s[0] + np.pi / 2) < 1e-9  # "hip hit the ground (th1=-pi/2)"


# What each message says, checked at its witness on the start and on walker.heelstrike's state
# (theta1-, theta1'-, theta2-, theta2'-) where the stride ended.
MESSAGE_HOLDS = {
    walker.FALL_NONE: lambda th, dth, s, t, t_max: (
        abs(2 * s[0] - s[2]) < 1e-12 and s[0] < 0 and 2 * s[1] - s[3] < 0
    ),
    walker.FALL_BACKWARD: lambda th, dth, s, t, t_max: (
        th > GAMMA and abs(dth) < 2 * np.sin((th - GAMMA) / 2)  # E < 1, on the saddle's far side
    ),
    walker.FALL_HIP_GROUND: _hip_down,
    walker.FALL_CONTACT_AWAY: _hip_down,
    walker.FALL_TIMEOUT: lambda th, dth, s, t, t_max: t == t_max,
    walker.FALL_INVALID: lambda th, dth, s, t, t_max: th <= 0,
}
