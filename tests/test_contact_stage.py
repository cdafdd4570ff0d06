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

    dmin = float(con["min_distance"])
    assert dmin == pytest.approx(nearest.min(), rel=1e-14)
    c = np.array([float(con["contact_theta1"]), float(con["contact_dtheta1"])])
    b = np.array([float(con["boundary_theta1"]), float(con["boundary_dtheta1"])])
    k = np.nonzero((pts == c).all(axis=1))[0]
    assert k.size >= 1 and nearest[k[0]] == pytest.approx(dmin, rel=1e-14)  # a sample attaining it
    j = np.nonzero((cells == b).all(axis=1))[0]
    assert j.size == 1  # a cell centre outside B ...
    assert np.hypot(*(c - b)) == pytest.approx(dmin, rel=1e-14)  # ... at the smallest distance
