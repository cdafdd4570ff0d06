"""The contact stage read back: the attractor's distance to the complement of B (paper Fig. 13),
against a brute-force numpy computation on the steps store it read.

Run in-process with the pipeline's Runner on the smoke grid (32^2, rotated window) at gamma = 0.019
and 0.01903 (chaotic attractors; 0.01903 is the paper's Fig. 13B, just before the crisis): every
variable of the store is recomputed here with plain numpy, every attractor sample against every
cell outside B.
"""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.engine import Executor, Runner
from pipeline.results import compose, open_path


@pytest.fixture(scope="module", params=[0.019, 0.01903])
def stores(request, tmp_path_factory):
    root = tmp_path_factory.mktemp("contact")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(root)
        cfg = compose(["grid=smoke", f"output.root={root / 'out'}"], gamma=request.param)
        ex = Executor("", 2, progress=False)
        try:
            runner = Runner(ex)
            paths = {name: runner.ensure(name, cfg).path for name in ("steps", "attractor", "contact")}
        finally:
            ex.close()
    return request.param, {name: open_path(p) for name, p in paths.items()}


def test_contact_store_equals_brute_force(stores):
    """``distance`` of each attractor sample is the minimum Euclidean distance in (theta1, theta1')
    to the cells of the steps store outside B (1e-14 relative); ``min_distance`` is their minimum;
    ``contact_*`` is a sample attaining it and ``boundary_*`` a cell outside B at exactly that
    distance from it; the samples are the attractor store's, at the same slope."""
    gamma, ds = stores
    steps, att, con = ds["steps"], ds["attractor"], ds["contact"]
    assert steps.attrs["gamma"] == att.attrs["gamma"] == con.attrs["gamma"] == gamma
    np.testing.assert_array_equal(con["theta1"].values, att["theta1"].values)
    np.testing.assert_array_equal(con["dtheta1"].values, att["dtheta1"].values)
    assert att.attrs["period"] == 0  # chaotic here (test_attractor: positive exponent at 0.019)

    out = ~steps["in_basin"].values
    assert 0 < out.sum() < out.size
    cells = np.column_stack([steps["theta1"].values[out], steps["dtheta1"].values[out]])
    pts = np.column_stack([att["theta1"].values, att["dtheta1"].values])
    assert np.all(np.isfinite(pts)) and pts.shape[0] > 100
    nearest = np.concatenate(  # every sample against every cell, in blocks of 1000 samples
        [
            np.sqrt((p[:, None, 0] - cells[None, :, 0]) ** 2 + (p[:, None, 1] - cells[None, :, 1]) ** 2).min(
                1
            )
            for p in np.array_split(pts, max(1, pts.shape[0] // 1000))
        ]
    )
    np.testing.assert_allclose(con["distance"].values, nearest, rtol=1e-14, atol=0)

    # the grid's own estimate: the brute-force minimum
    assert float(con["min_distance_grid"]) == pytest.approx(nearest.min(), rel=1e-14)
    # the measured closest approach: a stored sample, a point outside B at exactly that distance,
    # no farther than the grid's estimate, its error bar in order
    dmin, lower = float(con["min_distance"]), float(con["min_distance_lower"])
    c = np.array([float(con["contact_theta1"]), float(con["contact_dtheta1"])])
    b = np.array([float(con["boundary_theta1"]), float(con["boundary_dtheta1"])])
    inside = np.array([float(con["inside_theta1"]), float(con["inside_dtheta1"])])
    assert (pts == c).all(axis=1).any()
    assert np.hypot(*(c - b)) == pytest.approx(dmin, rel=1e-12)
    assert 0 <= lower <= dmin <= nearest.min() * (1 + 1e-12)
    assert np.hypot(*(b - inside)) <= float(con["min_distance_bracket"]) * (1 + 1e-9)


def test_contact_points_are_what_they_claim(stores):
    """Independently of the measurement: the point it found outside B is outside B and the end of
    its bracket inside B is in B (walker.count_steps, plain rule, the steps store's n_max); and 400
    random points of the disk of radius min_distance_lower around the contact sample are all in B
    (what the lower end of the error bar claims, at the local grid's resolution)."""
    import walker

    gamma, ds = stores
    con, steps = ds["contact"], ds["steps"]
    n_max = int(steps.attrs["n_max"])

    def walked(th, dth):
        return walker.count_steps(np.asarray(th, float), np.asarray(dth, float), gamma, n_max)[0]

    assert walked(float(con["boundary_theta1"]), float(con["boundary_dtheta1"])) < n_max
    assert walked(float(con["inside_theta1"]), float(con["inside_dtheta1"])) == n_max
    rng = np.random.default_rng(7)
    r = float(con["min_distance_lower"]) * np.sqrt(rng.uniform(0, 1, 400))
    a = rng.uniform(0, 2 * np.pi, 400)
    th = float(con["contact_theta1"]) + r * np.cos(a)
    dth = float(con["contact_dtheta1"]) + r * np.sin(a)
    assert np.all(walked(th, dth) == n_max)


def test_distance_by_sample_count(stores):
    """The convergence curve: counts halve from all the samples down to MIN_COUNT; over the first
    ``count`` samples the distance is no larger than the grid's brute-force nearest cell outside B
    for those samples, never rises with the count, ends at most at min_distance, and
    samples_settled / samples_converged say what the curve shows."""
    from walker.metrics.contact import MIN_COUNT

    _, ds = stores
    steps, att, con = ds["steps"], ds["attractor"], ds["contact"]
    counts, dist = con["count"].values, con["min_distance_by_count"].values
    low = con["min_distance_lower_by_count"].values
    n = att["theta1"].size
    assert counts[-1] == n and counts[0] >= MIN_COUNT and counts[0] // 2 < MIN_COUNT
    np.testing.assert_array_equal(counts[1:], 2 * counts[:-1] + (counts[1:] % 2))
    # the curve pools every pair measured: at all samples it is at most the all-sample measurement
    assert dist[-1] <= float(con["min_distance"])
    assert np.all(np.diff(dist) <= 0) and np.all((0 <= low) & (low <= dist))
    out = ~steps["in_basin"].values
    cells = np.column_stack([steps["theta1"].values[out], steps["dtheta1"].values[out]])
    pts = np.column_stack([att["theta1"].values, att["dtheta1"].values])
    for k, c in zip(counts, dist, strict=True):
        p = pts[:k]
        grid = np.sqrt(((p[:, None, :] - cells[None, :, :]) ** 2).sum(-1)).min()
        assert c <= grid * (1 + 1e-12)
    tol, settled = con.attrs["sample_tol"], con.attrs["samples_settled"]
    within = np.abs(dist - dist[-1]) <= tol * dist[-1]
    k = int(np.searchsorted(counts, settled))
    assert counts[k] == settled and within[k:].all() and (k == 0 or not within[k - 1])
    assert con.attrs["samples_converged"] == bool(within[-2])
    assert float(con["min_distance_settled"]) == dist[k]


def test_contact_convergence_follows_the_prefix_minimum(monkeypatch):
    """With a stand-in measurement whose answer is known (the distance of the prefix's samples to a
    fixed point, the closest sample reported), the curve is the running minimum over prefixes of
    N / 2^k samples, prefixes holding a measured sample reuse it, and settled / converged /
    extrapolated follow their definitions."""
    from walker.metrics import contact as mc

    rng = np.random.default_rng(5)
    z = rng.normal(size=(1000, 2))
    q = np.array([3.0, 0.0])
    calls = []

    def fake(samples, *args, **kwargs):
        s = np.asarray(samples)
        d = np.hypot(*(s - q).T)
        j = int(np.argmin(d))
        calls.append(s.shape[0])
        return None, mc.Contact(
            float(d[j]),
            0.5 * float(d[j]),
            0.0,
            0.0,
            tuple(s[j]),
            tuple(q),
            tuple(s[j]),
            0.0,
            0,
            0,
            None,
            None,
            None,
        )

    monkeypatch.setattr(mc, "measure_contact", fake)
    conv = mc.contact_convergence(z, None, None, None, 0.011, 100, min_count=50, tol=0.01)
    assert conv.counts.tolist() == [62, 125, 250, 500, 1000]
    d = np.hypot(*(z - q).T)
    expect = np.array([d[:n].min() for n in conv.counts])
    np.testing.assert_array_equal(conv.distance, expect)
    np.testing.assert_array_equal(conv.lower, 0.5 * expect)
    # one measurement for all samples, one more for each prefix that lacks every sample measured
    first = [int(np.argmin(d[:n])) for n in conv.counts]
    assert calls[0] == 1000 and len(calls) == 1 + sum(first[k] != first[k + 1] for k in range(4))
    assert conv.measured.tolist() == [first[k] != first[k + 1] for k in range(4)] + [True]
    within = np.abs(expect - expect[-1]) <= 0.01 * expect[-1]
    k = int(np.flatnonzero(~within)[-1]) + 1 if not within.all() else 0
    assert conv.settled == conv.counts[k] and conv.converged == (k < 4)
    with pytest.raises(ValueError, match="^min_count must be"):
        mc.contact_convergence(z, None, None, None, 0.011, 100, min_count=0)
    with pytest.raises(ValueError, match="^tol must be"):
        mc.contact_convergence(z, None, None, None, 0.011, 100, tol=1.5)


def test_contact_convergence_pools_pairs_across_counts(monkeypatch):
    """A measurement that misses the nearest sample of what it is given (it only looks at the later
    half): a pair found for a prefix still bounds every larger set, so the curve never rises and
    each value is the distance of a sample among that count's to the fixed outside point."""
    from walker.metrics import contact as mc

    rng = np.random.default_rng(6)
    z = rng.normal(size=(800, 2))
    q = np.array([3.0, 0.0])
    d = np.hypot(*(z - q).T)

    def partial(samples, *args, **kwargs):
        s = np.asarray(samples)
        j = s.shape[0] // 2 + int(np.argmin(np.hypot(*(s[s.shape[0] // 2 :] - q).T)))
        near = tuple(s[j])
        dj = float(np.hypot(*(s[j] - q)))
        return None, mc.Contact(dj, 0.0, 0.0, 0.0, near, tuple(q), near, 0.0, 0, 0, *[None] * 3)

    monkeypatch.setattr(mc, "measure_contact", partial)
    conv = mc.contact_convergence(z, None, None, None, 0.011, 100, min_count=50)
    assert np.all(np.diff(conv.distance) <= 0)
    full = partial(z)[1].distance
    assert conv.distance[-1] <= full
    for n, c in zip(conv.counts, conv.distance, strict=True):
        assert d[:n].min() <= c and np.any(d[:n] == c)
    # here a prefix's measurement finds a nearer pair than the all-sample one
    assert conv.distance[-1] < full
