"""Periodic orbits of S: the gamma = 0.009 gaits against Garcia et al. and an independent integrator,
the variational Jacobian (against a DOP853 variational integration, periods 1, 2 and 4) and the
finite-difference one, continuation, and the first flip of the long gait."""

import math

import numpy as np
import orbit_reference as ref
import pytest
from scipy.integrate import solve_ivp

from walker.doubling import flip_function, period_doubling
from walker.model import jump, rhs, section_state
from walker.orbits import continue_orbits, map_jacobian, periodic_orbit, short_period_orbit
from walker.stride import stride
from walker.variational import stride_jacobian

GAMMA = 0.009
# Garcia et al. (1998), long-period gait at gamma = 0.009 (their digits carry an error ~1e-10).
GARCIA_LONG = np.array([0.20031090049483, -0.19983247291764])
# Garcia et al. (1998), short-period gait at gamma = 0.009: the digits of Mariano Garcia's own
# simulation code that produced the paper's results (run_doubpend.m, "initial conditions gam=0.009
# short step to 1e-10", beside the long-step digits above and the multipliers "loc = 4.000, 0.459";
# public copy: github.com/KurayamaT/Garcia_origin, run_doubpend.m). Their stated accuracy is 1e-10.
GARCIA_SHORT = np.array([0.19393736960624, -0.20386692731962])
GARCIA_SHORT_MULTIPLIERS = np.array([4.000, 0.459])


def scipy_stride(theta1, dtheta1, gamma):
    """S by DOP853 (rtol = atol = 1e-12, max_step 0.01): first heelstrike with theta1 < 0, then T."""

    def f(t, y):
        return rhs(y[0], y[1], y[2], y[3], gamma)

    def contact(t, y):
        return 2.0 * y[0] - y[2]

    contact.direction = -1
    y0 = np.array(section_state(theta1, dtheta1))
    sol = solve_ivp(f, (0.0, 8.0), y0, method="DOP853", rtol=1e-12, atol=1e-12, max_step=0.01, events=contact)
    for t, y in zip(sol.t_events[0], sol.y_events[0], strict=True):
        if y[0] < 0.0:
            th1, d1, _, _ = jump(y[0], y[1])
            return np.array([th1, d1]), t
    raise AssertionError("no heelstrike with theta1 < 0")


@pytest.fixture(scope="module")
def long_gait():
    return periodic_orbit(GAMMA)


def test_long_gait_matches_garcia(long_gait):
    z = long_gait.points[0]
    assert long_gait.period == 1
    assert long_gait.residual < 1e-12
    assert np.max(np.abs(z - GARCIA_LONG)) < 1e-9


def test_long_gait_matches_independent_integrator(long_gait):
    z = long_gait.points[0]
    img, t = scipy_stride(z[0], z[1], GAMMA)
    assert np.max(np.abs(img - z)) < 1e-10
    assert abs(t - long_gait.step_times[0]) < 1e-9


def test_long_gait_step_time_and_multipliers(long_gait):
    assert abs(long_gait.step_times[0] - 3.88) < 0.01
    m = long_gait.multipliers
    assert abs(m[0].imag) > 0.1 and abs(m[0] - np.conj(m[1])) < 1e-12
    assert np.all(np.abs(m) < 1.0) and long_gait.stable


def test_jacobian_step_independence(long_gait):
    """The finite differences (method="differences") at three steps agree with the variational
    Jacobian that the orbit carries, to their own truncation error (~1e-11 at h = 1e-5)."""
    z = long_gait.points[0]
    base = np.linalg.eigvals(long_gait.jacobian)
    for h in (1e-5, 2e-5, 5e-6):
        jac = map_jacobian(z, GAMMA, method="differences", h=h)
        assert np.max(np.abs(jac - long_gait.jacobian)) < 1e-8
        assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(jac)) - np.sort_complex(base))) < 1e-7


def test_jacobian_matches_differences_of_scipy_map(long_gait):
    # An independent Jacobian: the same Richardson scheme on the DOP853 map with h = 2e-4, whose
    # truncation error (~1e-7, measured on S) and rounding (1e-12 / h) are both below 1e-6.
    z = long_gait.points[0]

    def central(h):
        cols = [
            (scipy_stride(*(z + h * e), GAMMA)[0] - scipy_stride(*(z - h * e), GAMMA)[0]) / (2 * h)
            for e in np.eye(2)
        ]
        return np.array(cols).T

    jac = (4.0 * central(1e-4) - central(2e-4)) / 3.0
    assert np.max(np.abs(jac - long_gait.jacobian)) < 1e-6


def test_short_period_gait(long_gait):
    """The unstable short-period gait at gamma = 0.009 against Garcia et al.'s published digits
    (GARCIA_SHORT, good to 1e-10; measured difference 2.0e-10, -1.2e-10) to 1e-9, as the long gait,
    and its multipliers against their printed 4.000, 0.459 to the last printed digit (measured 4.0039,
    0.4596: their three digits carry about 5e-3). Newton's seed (0.1939, -0.2039) is 1e-4 away, so
    this cannot pass by returning the seed."""
    orb = short_period_orbit(GAMMA)
    assert orb.residual < 1e-12
    assert np.max(np.abs(orb.points[0] - GARCIA_SHORT)) < 1e-9
    mult = np.sort(np.abs(orb.multipliers))[::-1]
    np.testing.assert_allclose(mult, GARCIA_SHORT_MULTIPLIERS, atol=5e-3)
    assert not orb.stable and np.max(np.abs(orb.multipliers)) > 1.0
    assert orb.step_times[0] < long_gait.step_times[0]


def test_short_period_gait_matches_independent_newton():
    """An independent computation of the short gait: orbit_reference.fixed_point (its own Newton and
    Jacobian) on the scipy DOP853 map (rtol = atol = 1e-13, tests/reference.py, the paper's
    equations written again), started from Garcia's digits: walker's point agrees to 1e-10 and
    Garcia's digits to 1e-9."""
    orb = short_period_orbit(GAMMA)
    z, _ = ref.fixed_point(ref.scipy_map, GARCIA_SHORT, GAMMA, 1, tol=1e-12)
    assert np.max(np.abs(orb.points[0] - z)) < 1e-10, orb.points[0] - z
    assert np.max(np.abs(GARCIA_SHORT - z)) < 1e-9


def scipy_stride_jacobian(theta1, dtheta1, gamma, max_step=0.01):
    """S and its Jacobian by DOP853 on the state and the variational equations (rtol = atol = 1e-13,
    ``max_step``), the paper's equations and jump written out here: the tangent flow ``Phi`` (4x2)
    at the first heelstrike with theta1 < 0, corrected for the event time (g = 2 theta1 - theta2,
    ``dt = -(grad g . Phi) / (2 theta1' - theta2')``), then the jump's derivative."""

    def f(t, u):
        th1, d1, th2, d2 = u[:4]
        s, c = math.sin(th1 - gamma), math.cos(th1 - gamma)
        s2, c2 = math.sin(th2), math.cos(th2)
        a = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [c, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [c + s * s2, 2 * d1 * s2, (d1 * d1 - c) * c2, 0.0],
            ]
        )
        return np.concatenate([[d1, s, d2, s + (d1 * d1 - c) * s2], (a @ u[4:].reshape(4, 2)).ravel()])

    def contact(t, u):
        return 2.0 * u[0] - u[2]

    contact.direction = -1
    s2, c2 = math.sin(2 * theta1), math.cos(2 * theta1)
    y0 = [theta1, dtheta1, 2 * theta1, (1 - c2) * dtheta1]
    p0 = [[1.0, 0.0], [0.0, 1.0], [2.0, 0.0], [2 * s2 * dtheta1, 1 - c2]]
    sol = solve_ivp(
        f,
        (0.0, 8.0),
        np.concatenate([y0, np.ravel(p0)]),
        method="DOP853",
        rtol=1e-13,
        atol=1e-13,
        max_step=max_step,
        events=contact,
    )
    for u in sol.y_events[0]:
        th1, d1, _, d2 = u[:4]
        if th1 < 0.0:
            phi = u[4:].reshape(4, 2)
            dt = -(2 * phi[0] - phi[2]) / (2 * d1 - d2)
            d_th = phi[0] + d1 * dt
            d_v = phi[1] + math.sin(th1 - gamma) * dt
            c, s = math.cos(2 * th1), math.sin(2 * th1)
            return np.array([-th1, c * d1]), np.array([-d_th, -2 * s * d1 * d_th + c * d_v])
    raise AssertionError("no heelstrike with theta1 < 0")


def _match(got, want):
    """Largest distance from a multiplier of ``want`` to the nearest of ``got``."""
    return max(float(np.min(np.abs(np.asarray(got) - w))) for w in want)


@pytest.mark.parametrize("gamma, period", [(GAMMA, 1), (0.016, 2), (0.0178, 4)])
def test_multipliers_match_a_dop853_variational_integration(gamma, period):
    """The multipliers of every period from walker's variational Jacobian agree with those of an
    independent DOP853 variational integration along the same orbit to 1e-10 (and each step's
    Jacobian of S to 1e-10 relative to its size); the finite differences were off by 2.7e-7 at
    period 4."""
    orb = periodic_orbit(gamma, period)
    prod = np.eye(2)
    for k, z in enumerate(orb.points):
        img, jac = scipy_stride_jacobian(z[0], z[1], gamma)
        np.testing.assert_allclose(img, orb.points[(k + 1) % period], rtol=0, atol=1e-10)
        mine = stride_jacobian(z[0], z[1], gamma)[4]
        assert np.max(np.abs(mine - jac)) <= 1e-10 * max(1.0, float(np.max(np.abs(jac)))), mine - jac
        prod = jac @ prod
    want = np.linalg.eigvals(prod)
    assert _match(orb.multipliers, want) <= 1e-10, (orb.multipliers, want)
    np.testing.assert_allclose(orb.jacobian, map_jacobian(orb.points[0], gamma, period), rtol=0, atol=0)


def test_period_four_multipliers_to_the_documented_accuracy():
    """walker's Jacobian of S^4 at every point of the stable period-4 orbit at gamma = 0.0178 gives
    its multipliers to 5e-8 against orbit_reference.jacobian at h = 1.25e-6 (Richardson with 2h;
    h = 6e-7 gives the same to 4e-9, h = 2.5e-6 to 2e-8: converged to ~1e-8, the tolerance leaves a
    factor 2.5 above that). The finite differences of map_jacobian (h = 1e-5) were off by 2.7e-7."""
    orb = periodic_orbit(0.0178, 4)
    for z in orb.points:
        want = np.sort(np.abs(np.linalg.eigvals(ref.jacobian(ref.walker_map, z, 0.0178, 4, h=1.25e-6))))
        got = np.sort(np.abs(np.linalg.eigvals(map_jacobian(z, 0.0178, 4))))
        np.testing.assert_allclose(got, want, rtol=0, atol=5e-8)


def test_stride_jacobian_takes_the_strides_of_stride():
    """The variational kernel integrates the stride with the single-point kernel's steps: its image,
    step time and fall code equal walker.stride's bit for bit, falls included (NaN Jacobian there)."""
    rng = np.random.default_rng(3)
    th = rng.uniform(0.02, 0.5, 400)
    dth = rng.uniform(-0.6, 0.1, 400)
    got = stride_jacobian(th, dth, 0.011)
    want = stride(th, dth, 0.011)
    for a, b in zip(got[:4], want, strict=True):
        np.testing.assert_array_equal(a, b)
    fell = want[3] != 0
    assert fell.any() and (~fell).any()
    assert np.all(np.isnan(got[4][fell])) and np.all(np.isfinite(got[4][~fell]))


def test_newton_failure_raises():
    with pytest.raises(ValueError, match="fell|converge"):
        periodic_orbit(GAMMA, guess=[0.6, -0.1])


def test_continuation_is_smooth_and_loses_stability():
    gammas = np.linspace(0.012, 0.0165, 10)
    br = continue_orbits(gammas)
    assert br.converged.all()
    assert np.max(br.residual) < 1e-12
    assert br.stable[0] and not br.stable[-1]
    # The branch is smooth: second differences of theta1 are small against first differences.
    th = br.points[:, 0, 0]
    assert np.max(np.abs(np.diff(th, 2))) < 0.1 * np.max(np.abs(np.diff(th)))


def test_first_flip_near_0_0151():
    pd = period_doubling(0.0145, 0.0155, 1)
    assert 0.0150 < pd.gamma < 0.0152
    m = pd.orbit.multipliers
    assert np.min(np.abs(m + 1.0)) < 1e-8
    assert abs(flip_function(pd.orbit)) < 1e-8
    v = pd.flip_vector
    assert np.allclose(pd.orbit.jacobian @ v, -v, atol=1e-7)


def test_period_two_without_guess_is_a_true_period_two():
    orb = periodic_orbit(0.016, 2)
    assert orb.residual < 1e-12 and orb.stable
    assert math.dist(orb.points[0], orb.points[1]) > 1e-4
