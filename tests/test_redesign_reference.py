"""Behaviour kept, on any machine: the smoke grid at two slopes, a refined 128^2 grid and a chaotic
attractor give the stores recorded in tests/data/reference.json by tests/data/make_reference.py (it
names the commit and machine; its integer and bool arrays equal bit for bit those main 51e6651
computed before the structure redesign, whose digests, recorded on an Intel Xeon, this test compared
until floats recorded on one machine failed on another).

Integer and bool arrays (step counts, fall codes, labels, NaN masks) are compared exactly: none of
them differed between the builds below. Floats are compared within the tolerances below, since they
differ in their last bits where libm, numpy's SIMD dispatch or the CPU differ (measured on one AMD
EPYC: the default build against ``NUMBA_CPU_NAME=generic``, and that with
``NPY_DISABLE_CPU_FEATURES=X86_V3 OPENBLAS_CORETYPE=Nehalem``). A float array longer than
pipeline.testing.SUMMARY_SAMPLES is recorded as a sparse sample and its mean, std and quantiles. A
chaotic attractor's samples share nothing across machines after a few dozen steps, so there only the
invariants are compared: period, Lyapunov exponent, the distribution of the samples."""

from __future__ import annotations

import glob
import json
import os

import numpy as np
import pytest
import zarr

from pipeline.testing import SUMMARY_QUANTILES, run_cli, store_arrays, store_key, summary_values

REFERENCE = json.load(open(os.path.join(os.path.dirname(__file__), "data", "reference.json")))

# Floats that a bounded number of well-conditioned operations give, or that converge onto a stable
# orbit (samples of a periodic attractor, coordinates, closest approaches, areas and fits): measured
# across builds up to 1.5e-13 relative (a few ulp; the linearized solve's condition number is ~10);
# 1e-12 leaves a factor of 7 at least, while a change of method or parameters moves them by far more.
ATOL, RTOL = 1e-12, 1e-12
# The bisection for W^cs stops at a bracket of manifolds.bisect_tol = 1e-12: a probe within rounding
# of the separatrix may fall either way and move the midpoint by up to a bracket (measured 8.6e-13).
TOLERANCES = {("manifolds", "dtheta1_numeric"): (1e-11, 0.0)}
# A state after n steps on the way to a fall: the walkers that fall late linger near the saddle (the
# short period-1 gait, unstable multiplier 4.3 at gamma = 0.011, 4.9 at 0.016), which multiplies a
# last-bit difference by up to GROWTH each step: tolerance ATOL * GROWTH**n (measured 2.9e-9 after 17
# steps, 2.1e-10 after 11), ATOL where the walker did not fall.
END_STATES = ("theta1_end", "dtheta1_end")
GROWTH = 5.0
# The Lyapunov exponent of a periodic attractor averages central differences at h = 1e-6, whose
# rounding error (~eps / h per Jacobian entry) differs across builds: measured 1.8e-9.
LYAPUNOV_PERIODIC = 1e-7
# A chaotic attractor (n_samples = 20000): 16 seeds at gamma = 0.019 (walker.attractor.attractor,
# each as unlike the others as two machines' runs) spread the Lyapunov exponent with sd 0.0022, and
# each statistic of the samples (mean, std, quantiles) with sd at most 0.009 of the samples' std: the
# bounds are 6 and 8 standard deviations of the difference of two runs.
LYAPUNOV_CHAOTIC = 0.02
SPREAD_CHAOTIC = 0.1


@pytest.mark.parametrize("run", sorted(REFERENCE["runs"]))
def test_stores_match_the_reference(run, tmp_path):
    """The run's stores are those of the reference (same stores, every recorded array within its
    tolerance, the attractor's invariants within theirs)."""
    root = tmp_path / "out"
    args = [f"output.root={root}", f"hydra.run.dir={tmp_path}/h", f"hydra.sweep.dir={tmp_path}/m"]
    res = run_cli([*REFERENCE["runs"][run], *args], tmp_path)
    assert res.returncode == 0, res.stderr
    got = {store_key(p): p for p in glob.glob(str(root / "store" / "*" / "*.zarr"))}
    want = REFERENCE["stores"][run]
    assert sorted(got) == sorted(want)
    problems = [p for key in sorted(want) for p in mismatches(key, got[key], want[key])]
    assert not problems, "\n".join(problems)


def mismatches(key, path, want) -> list:
    """What of store ``path`` differs from its reference ``want`` beyond the tolerances: one line each.
    Arrays a store gained after the reference was recorded are not compared."""
    stage = key.split("/")[0]
    arrays = store_arrays(path)
    attrs = dict(zarr.open_group(path, mode="r", zarr_format=2).attrs)
    out = [
        f"{key}: attr {k} = {attrs.get(k)!r}, reference {v!r}"
        for k, v in want["attrs"].items()
        if k != "lyapunov" and attrs.get(k) != v
    ]
    chaotic = stage == "attractor" and want["attrs"]["period"] == 0 and not want["attrs"]["fell"]
    if "lyapunov" in want["attrs"]:
        tol, ref = (LYAPUNOV_CHAOTIC if chaotic else LYAPUNOV_PERIODIC), want["attrs"]["lyapunov"]
        if not _close(attrs["lyapunov"], ref, tol):
            out.append(f"{key}: lyapunov {attrs['lyapunov']!r}, reference {ref!r} +- {tol}")
    end_tol = _end_state_tolerance(want["arrays"]) if stage == "steps" else None
    for name, rec in want["arrays"].items():
        a = arrays.get(name)
        if a is None or a.dtype != np.dtype(rec["dtype"]) or list(a.shape) != rec["shape"]:
            got = None if a is None else (a.dtype.str, list(a.shape))
            out.append(f"{key} {name}: dtype and shape {got}, reference {(rec['dtype'], rec['shape'])}")
        elif a.dtype.kind in "US":
            if a.ravel().tolist() != rec["values"]:
                out.append(f"{key} {name}: {a.ravel().tolist()}, reference {rec['values']}")
        elif a.dtype.kind != "f":
            n = int(np.count_nonzero(a != summary_values(rec)))
            if n:
                out.append(f"{key} {name}: {n} of {a.size} elements differ")
        else:
            tol = end_tol if name in END_STATES and end_tol is not None else _tolerance(stage, name, a)
            out += [f"{key} {name}: {m}" for m in _float_mismatches(a.ravel(), rec, tol, chaotic)]
    return out


def _tolerance(stage, name, a) -> np.ndarray:
    atol, rtol = TOLERANCES.get((stage, name), (ATOL, RTOL))
    return atol + rtol * np.abs(np.nan_to_num(a.ravel()))


def _end_state_tolerance(arrays) -> np.ndarray:
    """Per grid point: ATOL * GROWTH**steps where the walker fell, ATOL where it walked (flat)."""
    steps, fell = summary_values(arrays["steps"]).ravel(), summary_values(arrays["fall"]).ravel() != 0
    return np.where(fell, ATOL * GROWTH ** steps.astype(float), ATOL)


def _float_mismatches(flat, rec, tol, chaotic) -> list:
    """A float array against its record: the NaN mask exactly; unless ``chaotic`` the sample within
    ``tol`` (per element, flat) and the statistics within their bounds for such a difference (mean:
    mean tol, std: root mean square of tol, quantiles: max tol); if ``chaotic``, the statistics within
    SPREAD_CHAOTIC of the samples' std."""
    out = []
    nan = np.isnan(flat)
    if not np.array_equal(nan, summary_values(rec)):
        return [f"NaN at {int(np.count_nonzero(nan != summary_values(rec)))} other elements"]
    idx = np.arange(0, flat.size, rec["every"])
    want = np.array([np.nan if x is None else x for x in rec["sample"]], dtype=float)
    if not chaotic:
        bad = ~((flat[idx] == want) | (np.abs(flat[idx] - want) <= tol[idx]) | nan[idx])
        if bad.any():
            i = idx[np.argmax(bad)]
            out.append(
                f"{int(bad.sum())} of {idx.size} sampled elements differ, e.g. [{i}] {flat[i]!r} "
                f"against {want[np.argmax(bad)]!r} +- {tol[i]:.1e}"
            )
    if rec.get("mean") is None:
        return out
    fin, t = flat[~nan], tol[~nan]
    got = {"mean": fin.mean(), "std": fin.std(), "quantiles": np.quantile(fin, SUMMARY_QUANTILES)}
    if chaotic:
        bound = dict.fromkeys(got, SPREAD_CHAOTIC * rec["std"])
    else:
        bound = {"mean": t.mean(), "std": np.sqrt(np.mean(t**2)), "quantiles": t.max()}
    for k, g in got.items():
        if not np.all(np.abs(np.asarray(g) - np.asarray(rec[k])) <= bound[k]):
            out.append(f"{k} {np.asarray(g).tolist()}, reference {rec[k]} +- {bound[k]:.1e}")
    return out


def _close(a, b, tol) -> bool:
    return bool(np.isnan(a) and np.isnan(b)) or abs(a - b) <= tol


def test_the_comparison_tells_rounding_from_a_change(tmp_path):
    """mismatches against a store's own record: last-bit differences pass; a changed step count, a
    float changed beyond its tolerance (in the sample or, off it, in the statistics) or a new NaN are
    reported; the end state of a walker that fell
    after 10 steps may move by what GROWTH allows, one that walked may not; a chaotic attractor's
    samples may come in another order (another trajectory of the same distribution), a periodic
    attractor's may not."""
    import xarray as xr

    from pipeline.testing import store_summary

    rng = np.random.default_rng(0)
    steps = np.full((8, 8), 200, np.int16)
    fall = np.zeros((8, 8), np.int8)
    steps[0, 0], fall[0, 0] = 10, 2
    end, x = rng.uniform(0.1, 0.2, (8, 8)), rng.uniform(-1.0, 1.0, 200)

    def write(attrs=None, **change):
        d = {"steps": steps, "fall": fall, "theta1_end": end, "theta1": x, **change}
        grid = {k: (("y", "x"), d[k]) for k in ("steps", "fall", "theta1_end")}
        path = str(tmp_path / f"{len(os.listdir(tmp_path))}.zarr")
        xr.Dataset({**grid, "theta1": ("s", d["theta1"])}, attrs=attrs or {}).to_zarr(path, zarr_format=2)
        return path

    want = {"arrays": store_summary(write()), "attrs": {}}

    def check(**change):
        return mismatches("steps/gamma=0.011", write(**change), want)

    def bump(a, index, by):
        out = a.copy()
        out[index] += by
        return out

    assert check() == [] and check(theta1=x * (1 + 4e-16), theta1_end=end * (1 - 4e-16)) == []
    assert "1 of 29 sampled elements differ" in check(theta1=bump(x, 0, 1e-9))[0]  # 0 is always sampled
    assert check(theta1=bump(x, 1, 1e-6))[0].startswith("steps/gamma=0.011 theta1: mean")
    assert check(steps=bump(steps, (3, 4), -1)) == ["steps/gamma=0.011 steps: 1 of 64 elements differ"]
    assert check(theta1_end=bump(end, (0, 0), 1e-6)) == []  # fell after 10 steps: 1e-12 * 5**10 = 1e-5
    assert check(theta1_end=bump(end, (0, 1), 1e-9))  # walked: 1e-12
    assert "NaN" in check(theta1=bump(x, 7, np.nan))[0]
    for period, n_bad in ((0, 0), (1, 1)):
        attrs = {"period": period, "lyapunov": 0.4, "fell": False}
        want = {"arrays": store_summary(write(attrs)), "attrs": attrs}
        got = mismatches("attractor/gamma=0.019", write(attrs, theta1=rng.permutation(x)), want)
        assert len(got) == n_bad, got
