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
