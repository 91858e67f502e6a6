"""The paper's Sec. IV, reproduced on its own point-mass model (scenarios/paper-sec4-reduced*.yaml)."""

import math

import numpy as np
import pytest

from fwjsb.control.lyapunov import LYAPUNOV_COLUMNS, lyapunov_terms, pitch_lyapunov_matrix
from fwjsb.control.modes import controller_settings
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario


@pytest.fixture(scope="module")
def calm():
    return run(load_scenario(SCENARIO_DIR / "paper-sec4-reduced.yaml"))


@pytest.fixture(scope="module")
def disturbed():
    return run(load_scenario(SCENARIO_DIR / "paper-sec4-reduced-disturbed.yaml"))


@pytest.fixture(scope="module")
def boundary_layer():
    return run(load_scenario(SCENARIO_DIR / "paper-sec4-reduced.yaml", ["controller.sign=tanh",
                                                                        "controller.sign_epsilon=0.05"]))


def _after(flight, t0):
    return flight.frame[flight.frame.t_s >= t0]


def test_sec4_setup_is_the_papers(calm):
    sc = calm.scenario
    assert (sc.initial.x_m, sc.initial.y_m, sc.initial.heading_deg) == (10.0, -5.0, 0.0)
    assert (sc.initial.airspeed_mps, sc.initial.gamma_deg, sc.initial.pitch_deg) == (1.0, 8.0, 8.0)
    assert sc.path.radius_m == 20.0 and sc.duration_s == 60.0 and sc.controller.mode == "paper"
    assert calm.frame.t_s.iloc[-1] == pytest.approx(60.0, abs=2e-3)


def test_airspeed_within_1_percent_of_v_d_by_5s(calm):
    v = _after(calm, 5.0).airspeed_mps
    worst = float(np.max(np.abs(v - calm.airspeed_ref_mps)) / calm.airspeed_ref_mps)
    assert worst < 0.01, f"airspeed off v_d = {calm.airspeed_ref_mps:.3f} m/s by {100 * worst:.3f} % after 5 s"


def test_gamma_within_0p1_deg_of_gamma_d_by_10s(calm):
    late = _after(calm, 10.0)
    worst = math.degrees(float(np.max(np.abs(late.gamma_rad - late.gamma_ref_rad))))
    assert worst < 0.1, f"gamma off gamma_d by {worst:.4f} deg after 10 s"


def test_flight_path_angle_follows_eq_model_longitudinal(calm, airframe):
    """gamma's recorded rate against eq. model_longitudinal's m v gamma' = T sin(alpha) + L - m g cos(gamma),
    evaluated on the recorded columns (alpha is theta - gamma on this plant by construction, so the relation
    theta = alpha + gamma cannot fail here; the dynamics can)."""
    from fwjsb.airframe.model import G0

    df = calm.frame[(calm.frame.t_s > 1.0) & (calm.frame.t_s < 20.0)]
    t, gamma, v, alpha, thrust = (df[c].to_numpy() for c in ("t_s", "gamma_rad", "airspeed_mps", "alpha_rad",
                                                                "thrust_n"))
    lift = np.array([airframe.lift_drag_n(a, vi, 1.225)[0] for a, vi in zip(alpha, v, strict=True)])
    m = airframe.mass_kg
    model = (thrust * np.sin(alpha) + lift - m * G0 * np.cos(gamma)) / (m * v)
    measured = np.gradient(gamma, t)
    assert np.abs(model).max() > 0.02  # gamma still moves: the comparison has something to compare
    np.testing.assert_allclose(measured[5:-5], model[5:-5], atol=1e-5)


def test_nominal_start_overshoots_slightly_while_u1_stays_positive(calm):
    """docs/paper-choices.md: the peak is 0.10 % above v_d at 0.147 s and u1 = T cos(alpha_d) stays positive."""
    df = calm.frame
    peak = df.airspeed_mps.idxmax()
    assert 1.0009 < df.airspeed_mps[peak] / calm.airspeed_ref_mps < 1.0011
    assert df.t_s[peak] == pytest.approx(0.147, abs=0.002)
    u1 = df.thrust_cmd_n * np.cos(df.alpha_cmd_rad)
    assert u1[df.t_s < 1.0].min() == pytest.approx(2.33, abs=0.01)


def test_literal_vd_runaway_depends_on_multiplying_k_v_by_m():
    literal = SCENARIO_DIR / "paper-sec4-reduced-literal-vd.yaml"
    assert run(load_scenario(literal)).fault.name == "overspeed"
    unscaled = run(load_scenario(literal, ["controller.gains.k_v=16.666666666666668"]))  # k_v / m
    assert unscaled.fault is None
    assert math.degrees(unscaled.frame.alpha_rad.iloc[-1]) == pytest.approx(11.6, abs=0.1)


def test_alpha_converges_near_the_best_lift_to_drag_angle(calm, airframe):
    alpha_end = math.degrees(calm.frame.alpha_rad.iloc[-1])
    best = math.degrees(airframe.best_lift_to_drag_alpha_rad())
    assert abs(alpha_end - best) < 0.3, f"alpha -> {alpha_end:.2f} deg; best L/D at {best:.2f} deg"


def test_path_errors_below_5cm_after_20s_without_disturbance(calm):
    late = _after(calm, 20.0)
    e_d, e_s = float(np.max(np.abs(late.e_d_m))), float(np.max(np.abs(late.e_s_m)))
    assert e_d < 0.05, f"|e_d| up to {e_d:.4f} m after 20 s"
    assert e_s < 0.05, f"|e_s| up to {e_s:.4f} m after 20 s"


def test_cross_track_below_10cm_after_20s_with_the_papers_psi_disturbance(disturbed):
    late = _after(disturbed, 20.0)
    e_d = float(np.max(np.abs(late.e_d_m)))
    assert disturbed.scenario.environment.psi_disturbance_amplitude == 20.0
    assert e_d < 0.1, f"|e_d| up to {e_d:.4f} m after 20 s with the 20 sin(0.5 t) heading disturbance"


def test_lyapunov_function_never_increases_beyond_1e_4_of_v0_per_sample(calm):
    v = calm.frame.lyapunov_v.to_numpy()
    rise = float(np.max(np.diff(v)) / v[0])
    assert rise <= 1e-4, f"V rose by {rise:.2e} V(0) in one sample"
    assert v[-1] < 1e-3 * v[0]


def test_lyapunov_columns_equal_the_one_sample_reference_bit_for_bit(calm):
    """V is computed from the recorded columns after the flight (fast path); lyapunov_terms per sample is the
    reference. The errors are rebuilt from what the law saw: v - v_d, gamma - gamma_d, theta - theta_d, q - q_d."""
    f = calm.frame
    gains, _ = controller_settings(calm.scenario.controller, calm.scenario.limits)
    p = pitch_lyapunov_matrix(gains.k_theta1, gains.k_theta2)
    entries = (float(p[0, 0]), float(p[0, 1]), float(p[1, 1]))
    for row in f.iloc[:: max(1, len(f) // 200)].itertuples():
        terms = lyapunov_terms(row.airspeed_mps - row.airspeed_ref_mps, row.gamma_rad - row.gamma_ref_rad,
                               row.theta_rad - row.theta_cmd_rad, row.q_rad_s - row.q_cmd_rad_s, row.e_s_m, row.e_d_m,
                               row.psi_tilde_rad, row.delta_rad, entries)
        recorded = tuple(getattr(row, name) for name in LYAPUNOV_COLUMNS)
        assert recorded == (sum(terms), *terms), f"row at t = {row.t_s} s"


def test_the_pitch_term_of_v_alone_does_grow_while_theta_d_moves(calm):
    """Said plainly: theta~' P theta~ is not monotone (theta_d = alpha_d + gamma_d moves as v and L change, and
    the law sets q_d = 0); the total V still falls because the speed term falls faster."""
    pitch = calm.frame.lyapunov_pitch.to_numpy()
    rise = float(np.max(np.diff(pitch)))
    assert rise > 1e-3, f"the pitch term's largest one-sample rise is {rise:.2e}"
    first = int(np.argmax(np.diff(pitch)))
    assert calm.frame.t_s.iloc[first] < 1.0, "it grows in the first second, while v climbs to v_d"


def test_exact_sign_chatters_at_the_sample_rate(calm):
    m = calm.metrics
    assert m["omega_sign_switches_per_s"] > 0.5 * calm.scenario.rate_hz, m["omega_sign_switches_per_s"]
    assert m["omega_max_after_5s_rad_s"] > 20.0, "omega switches across +-k_omega = 20.25 rad/s"


def test_boundary_layer_of_0p05_keeps_omega_below_1_rad_s_after_5s(boundary_layer):
    m = boundary_layer.metrics
    assert m["omega_max_after_5s_rad_s"] < 1.0, f"max |omega| after 5 s: {m['omega_max_after_5s_rad_s']:.3f}"
    assert m["cross_track_max_m"] < 0.05
