"""The paper's law as pure functions: hand-computed values, the proof's error dynamics, edge cases."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fwjsb.control.flores import (
    AirplaneConstants,
    FloresGains,
    PracticalChanges,
    TanhApproach,
    lateral_law,
    longitudinal_law,
    make_sign,
    sin_difference_ratio,
)
from fwjsb.control.lyapunov import pitch_lyapunov_matrix
from fwjsb.core.paths import Circle, FigureEight, wrap_angle
from fwjsb.core.states import Command
from fwjsb.plants.reduced import ReducedPlant

K = AirplaneConstants(mass_kg=3.0, iyy_kg_m2=1.0, g=9.81, rho=1.225)
GAINS = FloresGains()


def test_longitudinal_law_matches_hand_computation(airframe):
    v, gamma, theta, q = 11.0, math.radians(3.0), math.radians(7.0), 0.2
    alpha = theta - gamma
    out = longitudinal_law(v, gamma, theta, q, alpha, 0.0, 13.0, math.radians(1.0), 0.0, GAINS, airframe, K)
    lift, drag = airframe.lift_drag_n(alpha, v, 1.225)
    u1 = drag + 3.0 * 9.81 * math.sin(gamma) - 3.0 * 50.0 * (11.0 - 13.0)
    u2 = -lift + 3.0 * 9.81 * math.cos(gamma) - 3.0 * 11.0 * 2.0 * math.radians(2.0)
    assert out.u1_n == pytest.approx(u1, rel=1e-12)
    assert out.u2_n == pytest.approx(u2, rel=1e-12)
    assert out.thrust_n == pytest.approx(math.hypot(u1, u2), rel=1e-12)  # eq. T_control
    assert out.alpha_d_rad == pytest.approx(math.asin(u2 / math.hypot(u1, u2)), rel=1e-12)  # eq. alpha_comand
    assert out.theta_d_rad == pytest.approx(out.alpha_d_rad + math.radians(1.0), rel=1e-12)
    tau = 1.0 * (-10.0 * (theta - out.theta_d_rad) - 5.0 * (q - 0.0))  # eq. control_tau
    assert out.tau_n_m == pytest.approx(tau, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(st.floats(9.0, 12.8), st.floats(-0.1, 0.1))
def test_longitudinal_law_gives_the_proofs_error_dynamics_when_alpha_equals_alpha_d(airframe, v, gamma):
    """At alpha = alpha_d, eq. model_longitudinal under the law gives v~' = -k_v v~ and gamma~' = -k_gamma gamma~
    (eq. vv, vgamma): the m and g we restored are the ones the proof needs. Only while u1 > 0 (slower than
    v_d): see the next test."""
    gamma_d = math.radians(1.0)
    def law(a):
        return longitudinal_law(v, gamma, a + gamma, 0.0, a, 0.0, 13.0, gamma_d, 0.0, GAINS, airframe, K)

    # the fixed point alpha = alpha_d(alpha) (L and D depend on alpha): bracket it, then bisect
    grid = np.linspace(-0.2, 0.25, 91)
    f = [law(a).alpha_d_rad - a for a in grid]
    i = next(i for i in range(len(grid) - 1) if f[i] * f[i + 1] <= 0)
    lo, hi = grid[i], grid[i + 1]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (law(lo).alpha_d_rad - lo) * (law(mid).alpha_d_rad - mid) <= 0:
            hi = mid
        else:
            lo = mid
    alpha = 0.5 * (lo + hi)
    out = law(alpha)
    assert abs(out.alpha_d_rad - alpha) < 1e-12, f"no fixed point alpha = alpha_d near {alpha}"
    plant = ReducedPlant(airframe, 100.0, g=K.g, rho=K.rho)
    d = plant.derivatives(0.0, np.array([v, gamma, alpha + gamma, 0.0, 0.0, 0.0, 0.0, 100.0]),
                          Command(out.thrust_n, 0.0, 0.0, 0.0))
    assert d[0] == pytest.approx(-50.0 * (v - 13.0), abs=1e-9)
    assert d[1] == pytest.approx(-2.0 * (gamma - gamma_d), abs=1e-9)


def test_paper_thrust_loses_the_sign_of_u1_so_a_fast_airplane_is_pushed_faster(airframe):
    """eq. T_control: T = |u| >= 0, so T cos(alpha_d) = |u1|; when too fast, u1 < 0 but the thrust still pushes."""
    v, gamma = 15.0, 0.0
    out = longitudinal_law(v, gamma, 0.05, 0.0, 0.05, 0.0, 13.0, 0.0, 0.0, GAINS, airframe, K)
    assert out.u1_n < -200.0, "too fast by 2 m/s: the law asks for -300 N along the path"
    assert out.thrust_n * math.cos(out.alpha_d_rad) == pytest.approx(-out.u1_n, rel=1e-9)
    practical = longitudinal_law(v, gamma, 0.05, 0.0, 0.05, 0.0, 13.0, 0.0, 0.0, GAINS, airframe, K,
                                 PracticalChanges(signed_thrust=True))
    assert practical.thrust_n == 0.0, "signed thrust: the propeller idles instead"


def test_lateral_law_matches_hand_computation():
    e_s, e_d, psi_t, v, cc = 0.3, -1.2, 0.4, 12.0, 1 / 20
    appr = TanhApproach(math.pi / 2.1, 0.5)
    sign = make_sign("exact", 0.05)
    out = lateral_law(e_s, e_d, psi_t, v, cc, GAINS, appr, sign)
    s_dot = 2.0 * 1 + v * math.cos(psi_t)  # eq. sdot
    delta = -(math.pi / 2.1) * math.tanh(0.5 * e_d)
    d_delta = -(math.pi / 2.1) * 0.5 / math.cosh(0.5 * e_d) ** 2
    omega = (cc * s_dot + d_delta * (v * math.sin(psi_t) - cc * e_s * s_dot)
             - v * e_d * (math.sin(psi_t) - math.sin(delta)) / (psi_t - delta)
             - 20.25 * math.copysign(1.0, psi_t - delta))  # eq. control_omega
    assert out.s_dot_mps == pytest.approx(s_dot, rel=1e-12)
    assert out.delta_rad == pytest.approx(delta, rel=1e-12)
    assert out.omega_rad_s == pytest.approx(omega, rel=1e-12)


def test_cross_term_is_finite_at_psi_tilde_equal_delta():
    for a in (-1.0, 0.0, 0.3, 1.4):
        assert sin_difference_ratio(a, a) == pytest.approx(math.cos(a), rel=1e-12)
        assert sin_difference_ratio(a + 1e-9, a) == pytest.approx(math.cos(a), rel=1e-6)
        assert sin_difference_ratio(a + 0.2, a) == pytest.approx((math.sin(a + 0.2) - math.sin(a)) / 0.2, rel=1e-12)
    appr = TanhApproach(math.pi / 2.1, 0.5)
    e_d = 2.0
    out = lateral_law(0.0, e_d, appr.value(e_d), 12.0, 0.0, GAINS, appr, make_sign("exact", 0.05))
    assert math.isfinite(out.omega_rad_s)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e3, 1e3, allow_nan=False), st.floats(0.01, 2.0))
def test_approach_angle_points_back_to_the_path_and_its_derivative_is_right(e_d, k_delta):
    appr = TanhApproach(math.pi / 2.1, k_delta)
    assert e_d * appr.value(e_d) <= 0.0
    assert abs(appr.value(e_d)) <= math.pi / 2.1
    h = 1e-6
    fd = (appr.value(e_d + h) - appr.value(e_d - h)) / (2 * h)
    assert appr.derivative(e_d) == pytest.approx(fd, abs=1e-5)
    assert appr.value_and_derivative(e_d) == (appr.value(e_d), appr.derivative(e_d))  # the law's one-tanh path


def test_sign_functions():
    exact, smooth = make_sign("exact", 0.05), make_sign("tanh", 0.05)
    assert (exact(2.0), exact(-0.1), exact(0.0)) == (1, -1, 0)
    assert smooth(0.05) == pytest.approx(math.tanh(1.0))
    assert abs(smooth(0.001)) < 0.05


def test_pitch_lyapunov_matrix_solves_the_lyapunov_equation():
    p = pitch_lyapunov_matrix(10.0, 5.0)
    a = np.array([[0.0, 1.0], [-10.0, -5.0]])
    np.testing.assert_allclose(p @ a + a.T @ p, -np.eye(2), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(p) > 0)
    np.testing.assert_allclose(p, [[1.35, 0.05], [0.05, 0.11]], atol=1e-12)  # by hand: p12 = 1/2k1, ...


def test_gains_are_validated():
    with pytest.raises(ValueError, match="k_v"):
        FloresGains(k_v=-1.0)
    with pytest.raises(ValueError, match="sign"):
        FloresGains(sign="soft")


@pytest.mark.parametrize("path", [Circle(0, 0, 20, True), Circle(3, 4, 35, False), FigureEight(0, 0, 150, 0.3)])
def test_error_kinematics_match_finite_differences_of_the_geometry(path):
    """eq. error_changed_model: the rates the law assumes equal what the geometry does."""
    x, y, psi, v, s, s_dot = 18.0, 4.0, 1.2, 13.0, 5.0, 11.0
    h = 1e-6

    def errors(t):
        e_s, e_d, psi_f = path.frenet_errors(s + s_dot * t, x + v * math.cos(psi) * t, y + v * math.sin(psi) * t)
        return e_s, e_d, wrap_angle(psi - psi_f)

    (es0, ed0, pt0), (es1, ed1, pt1) = errors(-h), errors(h)
    e_s, e_d, psi_t = errors(0.0)
    cc = path.curvature(s)
    assert (es1 - es0) / (2 * h) == pytest.approx(v * math.cos(psi_t) - s_dot + cc * e_d * s_dot, abs=1e-4)
    assert (ed1 - ed0) / (2 * h) == pytest.approx(v * math.sin(psi_t) - cc * e_s * s_dot, abs=1e-4)
    assert wrap_angle(pt1 - pt0) / (2 * h) == pytest.approx(0.0 - cc * s_dot, abs=1e-4)  # omega = 0 here


def test_practical_switches_default_off():
    assert not PracticalChanges().any
    assert PracticalChanges(signed_thrust=True).any


def test_point_mass_rk4_on_tuples_equals_the_numpy_formulation(airframe):
    """The plant integrates a tuple of floats (fast path); RK4 written with numpy arrays is the reference."""
    from fwjsb.plants.reduced import HeadingDisturbance, ReducedInitial

    plant = ReducedPlant(airframe, 1000.0, HeadingDisturbance(20.0, 0.5))
    plant.reset(ReducedInitial())
    plant.apply(Command(30.0, 0.1, 0.05, 0.3))
    x, h = np.array(plant.x), plant.dt
    for k in range(200):
        t = plant.t_s
        f = lambda t_, x_: np.array(plant.derivatives(t_, x_, plant._cmd))  # noqa: E731
        k1 = f(t, x)
        k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
        k4 = f(t + h, x + h * k3)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        assert plant.step()
        assert plant.x == tuple(x), f"step {k}"
