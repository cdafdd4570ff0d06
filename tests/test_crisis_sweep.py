"""The crisis sweep (task=crisis) read back: gamma_c, periods and distances against independent
computations, and the failure path of walker.crisis_sweep pinned.

The smoke experiment's sweep store is built in-process with the pipeline's Runner (as
``python -m pipeline +experiment=smoke task=crisis`` would) and every number in it is checked
against something that is not the sweep's own code: periods against a long brute-force orbit of S
(and the count of independently located flips below the slope), boundary distances against a
brute-force numpy minimum over the steps stores, the crisis bracket against the criterion evaluated
by iterating walker.stride directly and against the paper (the attractor still exists at 0.01903).
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import orbit_reference as ref
import pytest

import walker
from pipeline.engine import Executor, Runner
from pipeline.results import compose, open_path
from walker.doubling import period_doubling_cascade


def _build(root, overrides):
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(root)
        cfg = compose(["+experiment=smoke", "task=crisis", f"output.root={root / 'out'}", *overrides])
        ex = Executor("", 2, progress=False)
        try:
            res = Runner(ex).ensure("sweep", cfg)
        finally:
            ex.close()
    assert res.status == "computed"
    return cfg, open_path(res.path), os.path.dirname(os.path.dirname(res.path))


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The smoke experiment's sweep: slopes 0.0185 .. 0.0192 (4), crisis bracket [0.019, 0.0195]."""
    return _build(tmp_path_factory.mktemp("sweep_smoke"), [])


@pytest.fixture(scope="module")
def cascade_sweep(tmp_path_factory):
    """The smoke sweep over the cascade instead: 8 slopes 0.011 .. 0.0192 (no distances)."""
    over = ["sweep.gamma=[0.011,0.0192]", "sweep.n_gamma=8", "sweep.distance_every=0"]
    return _build(tmp_path_factory.mktemp("sweep_cascade"), over)


def test_crisis_found_inside_the_configured_bracket(smoke):
    """gamma_c is finite, the midpoint of a bracket inside the configured one and no wider than the
    tolerance, with no error; the paper's Fig. 13B still has the attractor at 0.01903, so the
    bracket's upper end is above it; and the criterion, evaluated here by iterating walker.stride
    from the same seeds (crisis_seeds perturbed samples of the gamma_ref attractor), holds for
    crisis_steps steps at the lower end and fails at the upper one."""
    cfg, ds, _ = smoke
    s, a = cfg["sweep"], ds.attrs
    assert a["crisis_error"] == ""
    lo, hi, gc = a["gamma_c_lo"], a["gamma_c_hi"], a["gamma_c"]
    assert all(math.isfinite(x) for x in (lo, hi, gc))
    assert s["crisis_bracket"][0] <= lo < hi <= s["crisis_bracket"][1]
    assert hi - lo <= s["crisis_tol"] and gc == 0.5 * (lo + hi)
    assert hi > 0.01903
    start = walker.attractor(s["gamma_ref"], s["n_transient"], s["n_samples"], 0).points
    idx = np.linspace(0, start.shape[0] - 1, s["crisis_seeds"]).round().astype(int)
    seeds = start[idx] + 1e-9 * np.random.default_rng(0).standard_normal((idx.size, 2))

    def steps_walked(gamma):
        z = seeds.copy()
        alive = np.full(z.shape[0], s["crisis_steps"])
        for k in range(s["crisis_steps"]):
            th, dth, _, f = walker.stride(z[:, 0], z[:, 1], gamma)
            alive[(f != 0) & (alive == s["crisis_steps"])] = k
            z = np.where((f == 0)[:, None], np.stack([th, dth], axis=1), z)
        return alive

    assert np.all(steps_walked(lo) == s["crisis_steps"])
    assert np.any(steps_walked(hi) < s["crisis_steps"])


def _brute_force_period(z0, gamma, n=3000):
    """Period of the attractor reached from ``z0`` after ``n`` plain iterations of S (0: none up to
    64, the orbit being chaotic or not converged); -1 when the orbit falls."""
    pts, _, fall = walker.orbit(z0[0], z0[1], gamma, n)
    return -1 if fall else ref.brute_force_period(pts)


def test_sweep_periods_match_brute_force_orbits(smoke, cascade_sweep):
    """The period stored at every slope of both sweeps equals the period of a 3000-step orbit of S
    iterated here from the stored last sample (smallest p with |z_(k+p) - z_k| <= 1e-9 over 256
    samples), and the stored exponent's sign says the same (where there is no period: positive, and
    above 0.1 by orbit_reference's two-trajectory method). A slope stored as fallen has no attractor:
    8 perturbed samples of the attractor at gamma_ref all fall within 20000 steps. Below the
    accumulation of the cascade the period is also 2^(number of flips below the slope), the flips
    located by orbit_reference.cascade_flips."""
    flips = ref.cascade_flips(ref.walker_map, period_doubling_cascade(3))
    seen = set()
    for cfg, ds, _ in (smoke, cascade_sweep):
        s = cfg["sweep"]
        for i, g in enumerate(ds["gamma"].values):
            period, fell = int(ds["period"].values[i]), bool(ds["fell"].values[i])
            if fell:
                assert period == 0 and np.isnan(ds["theta1"].values[i]).all()
                att = walker.attractor(s["gamma_ref"], s["n_transient"], s["n_samples"], 0).points
                starts = walker.perturbed_starts(att, 8, 1e-9, 1)
                n, _, _, f = walker.count_steps(starts[:, 0], starts[:, 1], float(g), 20000)
                assert np.all(n < 20000) and np.all(f != 0), (g, n)
                seen.add("fell")
                continue
            z0 = np.array([ds["theta1"].values[i, -1], ds["dtheta1"].values[i, -1]])
            assert _brute_force_period(z0, float(g)) == period, (g, period)
            lyap = float(ds["lyapunov"].values[i])
            if period == 0:  # chaotic: a positive exponent, also by the two-trajectory method
                assert lyap > 0 and ref.benettin_lyapunov(z0[None, :], float(g), 1000)[0] > 0.1, g
            else:
                assert lyap < 0, g
            if g < flips[-1]:
                assert period == 2 ** int(np.sum(np.array(flips) < g)), (g, period)
            seen.add(period)
    assert seen >= {1, 2, 4, 0, "fell"}, seen  # the two sweeps cover every kind of slope


def test_boundary_distance_is_the_brute_force_minimum(smoke):
    """At each distance slope (every distance_every-th sweep slope and sweep.distance_gammas),
    boundary_distance_grid equals the minimum, over the samples of that slope's attractor store and
    the cells of its steps store outside B, of the Euclidean distance in (theta1, theta1') --
    computed here with plain numpy, every sample against every cell -- to 1e-14; the measured
    boundary_distance is no larger, and its error bar is in order."""
    cfg, ds, store_root = smoke
    inputs = json.loads(ds.attrs["inputs"])  # the input stores the sweep recorded reading
    g_all = ds["gamma"].values
    want = np.unique(np.r_[g_all[:: cfg["sweep"]["distance_every"]], cfg["sweep"]["distance_gammas"]])
    np.testing.assert_allclose(ds["gamma_d"].values, want, rtol=0, atol=0)
    for i, g in enumerate(ds["gamma_d"].values):
        got, grid = float(ds["boundary_distance"].values[i]), float(ds["boundary_distance_grid"].values[i])
        att = open_path(os.path.join(store_root, "attractor", inputs[f"attractor_{i}"]))
        if att.attrs["fell"]:
            assert math.isnan(got)
            continue
        st = open_path(os.path.join(store_root, "steps", inputs[f"steps_{i}"]))
        assert st.attrs["gamma"] == pytest.approx(float(g), rel=1e-12)
        out = ~st["in_basin"].values
        cells = np.column_stack([st["theta1"].values[out], st["dtheta1"].values[out]])
        pts = np.column_stack([att["theta1"].values, att["dtheta1"].values])
        pts = pts[np.isfinite(pts[:, 0])]
        d = np.sqrt(((pts[:, None, :] - cells[None, :, :]) ** 2).sum(axis=-1)).min()
        assert grid == pytest.approx(d, rel=1e-14), (g, grid, d)
        assert 0 <= float(ds["boundary_distance_lower"].values[i]) <= got <= grid * (1 + 1e-12)


def test_first_flip_in_the_store(smoke):
    """The sweep's period_doublings (one asked for) is the first flip located independently
    (orbit_reference.cascade_flips on walker's map: 0.015088437941) to 1e-10."""
    _, ds, _ = smoke
    (g1,) = ds.attrs["period_doublings"]
    (want,) = ref.cascade_flips(ref.walker_map, period_doubling_cascade(1))
    assert abs(g1 - want) < 1e-10


CRISIS_KW = dict(
    n_transient=100,
    n_samples=50,
    n_doublings=0,
    crisis_tol=1e-4,
    crisis_steps=500,
    crisis_seeds=4,
    lifetime_offsets=[1e-4, 1e-3],
    n_lifetimes=4,
    lifetime_n_max=200,
)


@pytest.mark.parametrize(
    "gamma_ref, bracket, reason",
    [
        (0.019, (0.0195, 0.0200), "fails at the lower end 0.0195"),  # both ends above the crisis
        (0.0192, (0.019, 0.0195), "no attractor"),  # gamma_ref itself beyond the crisis
    ],
)
def test_crisis_sweep_reports_a_bracket_that_does_not_hold(gamma_ref, bracket, reason):
    """walker.crisis_sweep with a bracket across which the criterion does not change (both ends above
    the crisis: the criterion fails at both), or with no attractor at gamma_ref, returns NaN for
    gamma_c, its bracket and the lifetimes, no fit, and says why in crisis_error (non-empty),
    instead of a number."""
    r = walker.crisis_sweep([0.019], gamma_ref=gamma_ref, crisis_bracket=bracket, **CRISIS_KW)
    assert math.isnan(r.gamma_c) and math.isnan(r.gamma_c_lo) and math.isnan(r.gamma_c_hi)
    assert r.crisis_error and reason in r.crisis_error, r.crisis_error
    assert np.isnan(r.lifetime).all() and np.isnan(r.gamma_above).all() and r.fit is None
    assert r.sweep.period.tolist() == [0] and not r.sweep.fell[0]  # the sweep itself is unaffected
