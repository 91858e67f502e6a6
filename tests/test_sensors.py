"""The sensor layer (fwjsb.sensors.models) on synthetic true states: no JSBSim, a few seconds in all.

The true states are built here from an air-relative state (airspeed, alpha, beta, attitude) and a wind, with this
file's own rotation matrices, so that the alpha estimate is checked against an independent construction:

    air velocity, body axes:  V (cos a cos b, sin b, sin a cos b)
    air velocity, NED:        Rz(psi) Ry(theta) Rx(phi) times that;  ground velocity = air velocity + wind
    course = atan2(v_e, v_n) in the heading's branch, ground speed = |(v_n, v_e)|, gamma = atan2(-v_d, ground speed)
    level flight (v_d of the air velocity 0): tan(theta) = (sin(phi) sin(b) + cos(phi) sin(a) cos(b)) / (cos(a) cos(b))

Statistics are from long seeded runs (so every test is deterministic), with tolerances of about 3-4 standard
errors of the estimate for the sample sizes used: a white-noise standard deviation from N independent samples
has a relative standard error 1 / sqrt(2 N) (0.65% at N = 12000, checked to 3%); a first-order Markov process
with lag-1 correlation a has about (1 - a) / (1 + a) as many independent samples (its sigma is checked to 4-5%).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from fwjsb.core.errors import InputError
from fwjsb.core.states import ReducedState
from fwjsb.sensors.models import NOISE_FIELDS, SensorConfig, with_overrides
from fwjsb.sensors.models import Sensors as FilteredSensors
from fwjsb.sensors.presets import ARDUPILOT_SITL, PRESETS, PX4_GAZEBO, PX4_SIH

DT = 1.0 / 40.0  # the guidance rate of the shipped scenarios


def Sensors(config, **kw):  # noqa: N802 - the sensor layer as these tests read it
    """The sensors themselves: read through the fill-in estimator, whose fields are the raw samples (the navigation
    filter has its own tests, tests/test_navigation_filter.py)."""
    return FilteredSensors(config if config.truth else replace(config, estimator="fill_in"), **kw)
G = 9.80665
CALM = (0.0, 0.0, 0.0)
N_WHITE = 12000  # samples for a white-noise statistic
WIND = (-3.0, 2.5, 0.0)  # 3.9 m/s from the north-east-ish (blowing to the south-east)


def rotation_body_to_ned(phi, theta, psi):
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi),
                              math.sin(psi))
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return rz @ ry @ rx


def level_theta(alpha, beta, phi):
    return math.atan2(math.sin(phi) * math.sin(beta) + math.cos(phi) * math.sin(alpha) * math.cos(beta),
                      math.cos(alpha) * math.cos(beta))


def true_state(t_s=0.0, x_m=0.0, y_m=0.0, h_m=100.0, v_mps=13.0, alpha_deg=4.0, beta_deg=0.0, phi_deg=0.0,
               psi_deg=30.0, theta_deg=None, wind=CALM, p=0.0, q=0.0, r=0.0):
    """A consistent ReducedState: level flight unless theta_deg is given."""
    a, b, phi, psi = (math.radians(d) for d in (alpha_deg, beta_deg, phi_deg, psi_deg))
    theta = level_theta(a, b, phi) if theta_deg is None else math.radians(theta_deg)
    air_body = v_mps * np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
    vn, ve, vd = rotation_body_to_ned(phi, theta, psi) @ air_body + np.array(wind)
    vg = math.hypot(vn, ve)
    course = psi + (math.atan2(ve, vn) - psi + math.pi) % (2.0 * math.pi) - math.pi  # in the heading's branch
    return ReducedState(t_s=t_s, v_mps=v_mps, gamma_rad=math.atan2(-vd, vg), theta_rad=theta, q_rad_s=q,
                        alpha_rad=a, x_m=x_m, y_m=y_m, h_m=h_m, psi_rad=psi, course_rad=course,
                        ground_speed_mps=vg, phi_rad=phi, beta_rad=b, p_rad_s=p, r_rad_s=r, thrust_n=3.0)


def straight_flight(n, dt=DT, wind=CALM, **kw):
    """n states of steady flight, the position integrated along the ground velocity."""
    s0 = true_state(wind=wind, **kw)
    vn, ve = s0.ground_speed_mps * math.cos(s0.course_rad), s0.ground_speed_mps * math.sin(s0.course_rad)
    return [s0._replace(t_s=k * dt, x_m=s0.x_m + vn * k * dt, y_m=s0.y_m + ve * k * dt) for k in range(n)]


def steady_turn(n, dt=DT, wind=CALM, v_mps=13.0, phi_deg=30.0, psi0_deg=30.0, **kw):
    """n states of a level coordinated turn (turn rate g tan(phi) / V), the heading unwrapped."""
    rate_deg_s = math.degrees(G * math.tan(math.radians(phi_deg)) / v_mps)
    states, x, y = [], 0.0, 0.0
    for k in range(n):
        s = true_state(t_s=k * dt, x_m=x, y_m=y, v_mps=v_mps, phi_deg=phi_deg, psi_deg=psi0_deg + rate_deg_s * k * dt,
                       wind=wind, r=math.radians(rate_deg_s), **kw)
        states.append(s)
        x += s.ground_speed_mps * math.cos(s.course_rad) * dt
        y += s.ground_speed_mps * math.sin(s.course_rad) * dt
    return states


def measure_all(config, states, wind=CALM, seed=1, dt=DT):
    sensors = Sensors(config, seed=seed, dt_s=dt)
    sensors.reset(states[0], wind)
    return [sensors.measure(s, wind) for s in states]


def errors(measured, states, name):
    return np.array([getattr(m, name) - getattr(s, name) for m, s in zip(measured, states, strict=True)])


def lag1_correlation(e):
    e = e - e.mean()
    return float(np.dot(e[:-1], e[1:]) / np.dot(e, e))


def assert_white(e, sigma, rel_tol=0.03, name=""):
    n = len(e)
    assert abs(e.mean()) < 4.0 * sigma / math.sqrt(n), f"{name}: mean {e.mean():.3g} for sigma {sigma:.3g}, n {n}"
    assert abs(e.std() / sigma - 1.0) < rel_tol, f"{name}: std {e.std():.4g} vs sigma {sigma:.4g}"
    assert abs(lag1_correlation(e)) < 4.0 / math.sqrt(n), f"{name}: lag-1 correlation {lag1_correlation(e):.3f}"


def change_steps(values):
    """The steps at which a held value changes."""
    return [k for k in range(1, len(values)) if values[k] != values[k - 1]]


# --- none, seeds ------------------------------------------------------------------------------------------------


def test_none_preset_returns_the_true_state_object_itself():
    sensors = Sensors(PRESETS["none"], seed=3, dt_s=DT)
    for s in steady_turn(50, wind=WIND):
        assert sensors.measure(s, WIND) is s


def test_same_seed_gives_bit_identical_measurements_and_another_seed_differs():
    states = steady_turn(400, wind=WIND)
    a = measure_all(PX4_GAZEBO, states, WIND, seed=7)
    b = measure_all(PX4_GAZEBO, states, WIND, seed=7)
    c = measure_all(PX4_GAZEBO, states, WIND, seed=8)
    assert a == b
    for name in ("x_m", "h_m", "v_mps", "q_rad_s", "phi_rad", "psi_rad", "alpha_rad", "course_rad"):
        assert [getattr(m, name) for m in a] != [getattr(m, name) for m in c], name


def test_measure_without_reset_starts_the_flight_at_its_first_state():
    states = straight_flight(100, wind=WIND)
    sensors = Sensors(PX4_SIH, seed=5, dt_s=DT)
    assert [sensors.measure(s, WIND) for s in states] == measure_all(PX4_SIH, states, WIND, seed=5)


def test_reset_restarts_the_same_measurements():
    states = straight_flight(100, wind=WIND)
    sensors = Sensors(ARDUPILOT_SITL, seed=5, dt_s=DT)
    first = [sensors.measure(s, WIND) for s in states]
    sensors.reset(states[0], WIND)
    assert [sensors.measure(s, WIND) for s in states] == first


# --- gyro -------------------------------------------------------------------------------------------------------


def test_gyro_px4_sih_white_noise_per_axis_matches_sih_cpp():
    states = straight_flight(N_WHITE, p=0.1, q=-0.05, r=0.2)
    meas = measure_all(PX4_SIH, states)[1:]  # the first state has no IMU interval before it
    per_step = math.sqrt(PX4_SIH.imu_rate_hz * DT)  # the mean of the 5 samples of 200 Hz in a 40 Hz step
    for name, sigma in (("p_rad_s", 0.14), ("q_rad_s", 0.07), ("r_rad_s", 0.03)):
        assert_white(errors(meas, states[1:], name), sigma / per_step, name=name)


def test_gyro_turn_on_bias_sigma_over_1000_flights():
    config = with_overrides(PX4_GAZEBO, gyro_noise_x_rad_s=0.0, gyro_noise_y_rad_s=0.0, gyro_noise_z_rad_s=0.0,
                            gyro_bias_walk_rad_s_sqrt_s=0.0)
    s = true_state()
    biases = []
    for seed in range(1000):
        m = Sensors(config, seed=seed, dt_s=DT).measure(s, CALM)
        biases += [m.p_rad_s, m.q_rad_s, m.r_rad_s]
    biases = np.array(biases)
    assert abs(biases.mean()) < 4.0 * 0.0087 / math.sqrt(biases.size)
    assert abs(biases.std() / 0.0087 - 1.0) < 0.05, biases.std()


def test_gyro_bias_random_walk_increments_are_walk_times_sqrt_dt():
    config = with_overrides(SensorConfig(), gyro_bias_walk_rad_s_sqrt_s=3.8785e-5)
    states = straight_flight(N_WHITE)
    bias = errors(measure_all(config, states), states, "q_rad_s")
    assert_white(np.diff(bias), 3.8785e-5 * math.sqrt(DT), name="bias increment")
    assert bias[0] == 0.0 and np.all(np.diff(bias) != 0.0)  # a walk from the turn-on bias (0 here) on, every step


# --- GPS --------------------------------------------------------------------------------------------------------


def measured_gps_velocity(m):
    return (m.ground_speed_mps * math.cos(m.course_rad), m.ground_speed_mps * math.sin(m.course_rad),
            -m.ground_speed_mps * math.tan(m.gamma_rad))


def test_gps_px4_sih_position_error_is_sensorgpssim_markov_process():
    # one guidance step per GPS sample (8 Hz): the lag-1 correlation is PX4's _pos_markov_time, 0.76
    dt = 0.125
    states = straight_flight(20000, dt=dt, psi_deg=0.0)
    meas = measure_all(PX4_SIH, states, dt=dt)
    for name in ("x_m", "y_m"):
        e = errors(meas, states, name)
        assert abs(e.std() / 0.02462 - 1.0) < 0.05, (name, e.std())
        assert abs(lag1_correlation(e) - 0.76) < 0.02, (name, lag1_correlation(e))
        assert abs(e.mean()) < 0.1 * 0.02462


def test_gps_markov_error_steps_once_per_gps_sample_at_the_guidance_rate():
    # at 40 Hz the 8 Hz GPS holds each sample 5 steps; sample to sample the correlation is still 0.76
    states = [true_state(t_s=k * DT) for k in range(15000)]  # standing still: the error is the measurement
    x = np.array([m.x_m for m in measure_all(PX4_SIH, states)])[::5]
    assert abs(lag1_correlation(x) - 0.76) < 0.04, lag1_correlation(x)
    assert abs(x.std() / 0.02462 - 1.0) < 0.1, x.std()


def test_gps_px4_sih_velocity_error_is_sensorgpssim_markov_process():
    dt = 0.125
    states = straight_flight(20000, dt=dt, wind=WIND)
    meas = measure_all(PX4_SIH, states, WIND, dt=dt)
    true_v = np.array([measured_gps_velocity(s) for s in states])
    e = np.array([measured_gps_velocity(m) for m in meas]) - true_v
    for axis, sigma in ((0, 0.02376), (1, 0.02376), (2, 1.2 * 0.02376)):
        assert abs(e[:, axis].std() / sigma - 1.0) < 0.04, (axis, e[:, axis].std())
        assert abs(lag1_correlation(e[:, axis]) - 0.54) < 0.02, (axis, lag1_correlation(e[:, axis]))


def test_gps_px4_gazebo_velocity_error_is_white():
    dt = 0.4  # one step per sample (5 Hz behind the plugin's strict rate gate: 2.5 Hz, presets.PX4_GAZEBO)
    states = straight_flight(N_WHITE, dt=dt)
    meas = measure_all(with_overrides(PX4_GAZEBO, gps_delay_s=0.0), states, dt=dt)
    e = np.array([measured_gps_velocity(m) for m in meas]) - np.array([measured_gps_velocity(s) for s in states])
    assert_white(e[:, 0], 0.2 * math.sqrt(0.004), name="v_north")
    assert_white(e[:, 2], 0.4 * math.sqrt(0.004), name="v_down")


def test_gps_markov_conversion_reproduces_px4_per_sample_coefficients():
    # PX4 SensorGpsSim.hpp: n <- 0.76 n + 0.02 * 0.8 w and v <- 0.54 v + 0.4 * 0.05 w, per 8 Hz sample
    for sigma, tau, a, b in ((PX4_SIH.gps_pos_noise_m, PX4_SIH.gps_pos_tau_s, 0.76, 0.016),
                             (PX4_SIH.gps_vel_noise_mps, PX4_SIH.gps_vel_tau_s, 0.54, 0.02)):
        phi = math.exp(-0.125 / tau)
        assert phi == pytest.approx(a, rel=1e-12)
        assert sigma * math.sqrt(1.0 - phi * phi) == pytest.approx(b, rel=1e-12)


@pytest.mark.parametrize("delay_s, steps", [(0.0, 0), (0.1, 4), (0.12, 5), (0.3, 12)])
def test_gps_position_step_shows_exactly_the_delay_later_quantised_to_dt(delay_s, steps):
    config = SensorConfig(gps_delay_s=delay_s)  # GPS at every step, no noise
    k_step = 40
    states = [true_state(t_s=k * DT, x_m=0.0 if k < k_step else 10.0) for k in range(120)]
    x = [m.x_m for m in measure_all(config, states)]
    assert change_steps(x) == [k_step + steps]
    assert x[k_step + steps] == 10.0


def test_gps_delay_and_rate_together_ardupilot():
    # 100 ms = 4 steps of delay; then the step waits for the next 5 Hz sample (every 8 steps from step 0)
    k_step = 41
    states = [true_state(t_s=k * DT, x_m=0.0 if k < k_step else 10.0) for k in range(120)]
    x = [m.x_m for m in measure_all(ARDUPILOT_SITL, states)]
    assert change_steps(x) == [48]  # the first sample at or after step 41 + 4 = 45


@pytest.mark.parametrize("config, field, rate_hz", [
    (PX4_SIH, "x_m", 8.0), (PX4_SIH, "v_mps", 8.0), (PX4_SIH, "h_m", 20.0), (PX4_SIH, "ground_speed_mps", 8.0),
    (PX4_GAZEBO, "x_m", 2.5), (PX4_GAZEBO, "v_mps", 10.0), (PX4_GAZEBO, "h_m", 50.0),
    (ARDUPILOT_SITL, "x_m", 5.0), (ARDUPILOT_SITL, "v_mps", 10.0), (ARDUPILOT_SITL, "h_m", 100.0),
    (PX4_SIH, "alpha_rad", 20.0), (ARDUPILOT_SITL, "alpha_rad", 20.0),
])
def test_each_sensor_changes_only_at_its_rate(config, field, rate_hz):
    states = steady_turn(400, wind=WIND)
    values = [getattr(m, field) for m in measure_all(config, states, WIND)]
    steps = max(1, round(1.0 / (rate_hz * DT)))  # faster than the law: every step
    assert change_steps(values) == list(range(steps, 400, steps)), field


# --- airspeed, baro ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("v_mps", [9.0, 15.0])
def test_airspeed_noise_is_pitot_noise_over_rho_v(v_mps):
    config = with_overrides(PX4_SIH, airspeed_rate_hz=math.inf)  # a sample at every step, 1 Pa
    states = straight_flight(N_WHITE, v_mps=v_mps)
    e = errors(measure_all(config, states), states, "v_mps")
    assert_white(e, 1.0 / (1.225 * v_mps), name=f"V at {v_mps} m/s")  # dV/dq = 1 / (rho V)


def test_airspeed_noise_grows_as_the_airplane_slows():
    config = with_overrides(ARDUPILOT_SITL, airspeed_rate_hz=math.inf)
    spread = {}
    for v in (9.0, 15.0):
        states = straight_flight(5000, v_mps=v)
        spread[v] = errors(measure_all(config, states), states, "v_mps").std()
    assert spread[9.0] > spread[15.0]
    assert spread[9.0] / spread[15.0] == pytest.approx(15.0 / 9.0, rel=0.05)


def test_airspeed_negative_pressure_is_clipped_to_zero():
    config = SensorConfig(pitot_noise_pa=5.0)
    v = [m.v_mps for m in measure_all(config, straight_flight(2000, v_mps=1.0))]
    assert min(v) == 0.0 and all(math.isfinite(x) for x in v)  # q = 0.6 Pa against 5 Pa of noise


def test_baro_ardupilot_white_noise():
    states = straight_flight(N_WHITE)
    assert_white(errors(measure_all(ARDUPILOT_SITL, states), states, "h_m"), 0.2 / math.sqrt(3.0), name="h")


# --- attitude, heading estimates --------------------------------------------------------------------------------


def test_estimate_slow_errors_are_markov_with_their_sigma_and_correlation():
    # a short tau (0.1 s) gives many independent samples in a 300 s run; roll, pitch and heading each its own error
    config = with_overrides(SensorConfig(), attitude_error_sigma_rad=math.radians(1.0), attitude_error_tau_s=0.1,
                            heading_error_sigma_rad=math.radians(2.0), heading_error_tau_s=0.1)
    states = straight_flight(N_WHITE, phi_deg=20.0)
    meas = measure_all(config, states)
    for field, sigma in (("phi_rad", math.radians(1.0)), ("theta_rad", math.radians(1.0)),
                         ("psi_rad", math.radians(2.0))):
        e = errors(meas, states, field)
        assert abs(e.std() / sigma - 1.0) < 0.05, (field, e.std())
        assert abs(lag1_correlation(e) - math.exp(-DT / 0.1)) < 0.015, (field, lag1_correlation(e))
    assert abs(np.corrcoef(errors(meas, states, "phi_rad"), errors(meas, states, "theta_rad"))[0, 1]) < 0.05


def test_estimate_white_noise():
    config = with_overrides(SensorConfig(), attitude_noise_rad=math.radians(0.3), heading_noise_rad=math.radians(0.6))
    states = straight_flight(N_WHITE, phi_deg=20.0)
    meas = measure_all(config, states)
    for field, sigma in (("phi_rad", 0.3), ("theta_rad", 0.3), ("psi_rad", 0.6)):
        assert_white(errors(meas, states, field), math.radians(sigma), name=field)


def test_estimate_errors_of_the_presets_combine_slow_and_white():
    # the fill-in: 0.5 deg Markov (tau 10 s) + 0.1 deg white on roll; the white part alone decorrelates a step
    states = steady_turn(4000)
    e = errors(measure_all(PX4_SIH, states), states, "phi_rad")
    d = np.diff(e)  # the Markov part moves by ~ sigma sqrt(2 dt / tau) per step, the white part by sqrt(2) white
    expected = math.sqrt(2.0 * math.radians(0.1) ** 2 + math.radians(0.5) ** 2 * (1.0 - math.exp(-2 * DT / 10.0)))
    assert abs(d.std() / expected - 1.0) < 0.05


# --- alpha, flight-path angle, course, ground speed -------------------------------------------------------------


def assert_alpha_beta_match(meas, states, tol_deg=0.1):
    for m, s in zip(meas, states, strict=True):
        assert abs(math.degrees(m.alpha_rad - s.alpha_rad)) < tol_deg, (s.t_s, math.degrees(m.alpha_rad))
        assert abs(math.degrees(m.beta_rad - s.beta_rad)) < tol_deg, (s.t_s, math.degrees(m.beta_rad))


@pytest.mark.parametrize("wind", [CALM, WIND, (0.0, -6.0, 0.0)])
def test_alpha_estimate_in_level_flight_equals_true_alpha_with_truth_inputs(wind):
    states = straight_flight(200, wind=wind, alpha_deg=5.0, psi_deg=30.0)
    assert_alpha_beta_match(measure_all(SensorConfig(), states, wind), states)


@pytest.mark.parametrize("wind", [CALM, WIND])
def test_alpha_estimate_in_a_steady_turn_with_sideslip_equals_true_alpha_with_truth_inputs(wind):
    states = steady_turn(400, wind=wind, phi_deg=30.0, alpha_deg=6.0, beta_deg=2.0)
    meas = measure_all(SensorConfig(), states, wind)
    # held between its 20 Hz updates: compare at the updates (every other step at 40 Hz)
    assert_alpha_beta_match(meas[::2], states[::2])


@pytest.mark.parametrize("preset", ["px4_sih", "px4_gazebo", "ardupilot_sitl"])
def test_alpha_estimate_of_noise_free_presets_in_steady_wind_equals_true_alpha(preset):
    # the presets' GPS rate and delay do not matter while the velocity is constant
    states = straight_flight(200, wind=WIND, alpha_deg=5.0, psi_deg=30.0)
    assert_alpha_beta_match(measure_all(PRESETS[preset].scale(0.0), states, WIND), states)


def test_alpha_estimate_updates_at_most_at_20_hz_and_holds():
    for dt in (1.0 / 40.0, 1.0 / 30.0, 1.0 / 100.0):
        states = steady_turn(300, dt=dt)
        t = [m.t_s for m in measure_all(PX4_SIH, states, dt=dt)]
        alpha = [m.alpha_rad for m in measure_all(PX4_SIH, states, dt=dt)]
        times = [t[k] for k in change_steps(alpha)]
        assert min(np.diff(times)) >= 0.05 - 1e-9, (dt, min(np.diff(times)))


def test_alpha_estimate_is_zero_below_2_mps():
    states = straight_flight(10, v_mps=1.5)
    assert all(m.alpha_rad == 0.0 and m.beta_rad == 0.0 for m in measure_all(SensorConfig(), states))


def test_gamma_course_ground_speed_from_perfect_gps_equal_truth_in_a_climbing_turn_in_wind():
    states = steady_turn(200, wind=WIND, theta_deg=12.0)  # alpha 4, bank 30: climbing
    meas = measure_all(SensorConfig(), states, WIND)
    for name in ("gamma_rad", "course_rad", "ground_speed_mps", "x_m", "y_m", "h_m", "v_mps", "phi_rad",
                 "theta_rad", "psi_rad", "q_rad_s", "r_rad_s", "t_s", "thrust_n"):
        assert np.max(np.abs(errors(meas, states, name))) < 1e-9, name
    assert states[100].gamma_rad > 0.05


def test_course_and_heading_keep_the_branch_of_an_unwrapped_truth():
    states = steady_turn(2000, psi0_deg=350.0)  # the heading runs past 360 deg and on (not wrapped)
    meas = measure_all(PX4_GAZEBO, states)
    assert min(states[-1].psi_rad, states[-1].course_rad, meas[-1].psi_rad, meas[-1].course_rad) > 4.0 * math.pi
    assert np.max(np.abs(errors(meas, states, "psi_rad"))) < 4.0 * math.radians(2.0)  # 4 sigma of the fill-in
    # the course lags by the GPS delay (0.125 s at 40 Hz) and hold (0.4 s) in a turn of g tan(30 deg) / 13 m/s
    lag_rad = G * math.tan(math.radians(30.0)) / 13.0 * (0.125 + 0.4)
    assert np.max(np.abs(errors(meas, states, "course_rad"))) < lag_rad + math.radians(0.5)


# --- configuration ----------------------------------------------------------------------------------------------


def test_scale_multiplies_every_noise_figure_and_nothing_else():
    doubled = PX4_GAZEBO.scale(2.0)
    for name in SensorConfig.__dataclass_fields__:
        if isinstance(getattr(PX4_GAZEBO, name), str):  # the estimator's name
            assert getattr(doubled, name) == getattr(PX4_GAZEBO, name)
            continue
        factor = 2.0 if name in NOISE_FIELDS else 1.0
        assert getattr(doubled, name) == getattr(PX4_GAZEBO, name) * factor, name
    assert {"gyro_bias_turn_on_rad_s", "gps_pos_noise_m", "pitot_noise_pa", "baro_noise_m",
            "heading_error_sigma_rad"} <= set(NOISE_FIELDS)
    assert all(getattr(PX4_SIH.scale(0.0), name) == 0.0 for name in NOISE_FIELDS)


def test_scaled_noise_gives_exactly_scaled_errors_with_the_same_seed():
    states = [true_state(t_s=k * DT) for k in range(400)]  # standing still: the errors are all noise
    one, two = measure_all(PX4_SIH, states, seed=4), measure_all(PX4_SIH.scale(2.0), states, seed=4)
    for name in ("h_m", "x_m", "q_rad_s", "psi_rad"):
        np.testing.assert_allclose(errors(two, states, name), 2.0 * errors(one, states, name), rtol=1e-9,
                                   atol=1e-12, err_msg=name)


def test_each_sensor_has_its_own_random_stream():
    states = straight_flight(400)
    base = measure_all(PX4_SIH, states, seed=4)
    other = measure_all(with_overrides(PX4_SIH, baro_noise_m=0.5, gps_pos_noise_m=1.0), states, seed=4)
    for name in ("q_rad_s", "v_mps", "phi_rad", "psi_rad"):
        assert [getattr(m, name) for m in base] == [getattr(m, name) for m in other], name


def test_with_overrides_replaces_figures_and_refuses_unknown_or_impossible_ones():
    c = with_overrides(ARDUPILOT_SITL, gps_delay_s=0.3, baro_noise_m=0.5)
    assert (c.gps_delay_s, c.baro_noise_m, c.gps_rate_hz) == (0.3, 0.5, 5.0)
    with pytest.raises(InputError, match=r"sensors.gps_lag_ms: unknown sensor setting \(did you mean gps_delay_s\?\)"):
        with_overrides(c, gps_lag_ms=100)
    with pytest.raises(InputError, match="sensors.baro_noise_m: must be within 0-1000"):
        with_overrides(c, baro_noise_m=-0.1)
    with pytest.raises(InputError, match="sensors.gps_rate_hz: must be >= 0.001 Hz"):
        with_overrides(c, gps_rate_hz=0.0)
    with pytest.raises(InputError, match="sensors.gps_delay_s: must be a number"):
        with_overrides(c, gps_delay_s="0.1")


def test_presets_are_the_four_named_sources():
    assert list(PRESETS) == ["none", "px4_sih", "px4_gazebo", "ardupilot_sitl"]
    assert PRESETS["none"].truth and not any(PRESETS[p].truth for p in ("px4_sih", "px4_gazebo", "ardupilot_sitl"))
    # a few figures straight from the sources (see the comments in fwjsb/sensors/models.py)
    assert (PX4_SIH.gps_rate_hz, PX4_SIH.airspeed_rate_hz, PX4_SIH.pitot_noise_pa, PX4_SIH.baro_rate_hz) == (
        8.0, 8.0, 1.0, 20.0)
    assert (PX4_GAZEBO.gps_rate_hz, PX4_GAZEBO.gps_delay_s, PX4_GAZEBO.gyro_bias_turn_on_rad_s) == (2.5, 0.12, 0.0087)
    assert (ARDUPILOT_SITL.gps_rate_hz, ARDUPILOT_SITL.gps_delay_s) == (5.0, 0.1)
    # SIM_ARSPD_RND's uniform +-2 Pa goes onto V^2 / SIM_ARSPD_RATIO (1.99): a q noise of 1.99 rho / 2 x 2 / sqrt(3)
    assert ARDUPILOT_SITL.pitot_noise_pa == pytest.approx(1.99 * 1.225 / 2.0 * 2.0 / math.sqrt(3.0))
    assert ARDUPILOT_SITL.airspeed_filter_weight == 0.3  # AP_Airspeed: filtered = 0.7 filtered + 0.3 new
    assert (PX4_SIH.imu_rate_hz, PX4_GAZEBO.imu_rate_hz, ARDUPILOT_SITL.imu_rate_hz) == (200.0, 250.0, 1000.0)
    assert all(PRESETS[p].estimator == "ekf" for p in ("px4_sih", "px4_gazebo", "ardupilot_sitl"))
    assert all(PRESETS[p].alpha_rate_hz == 20.0 for p in PRESETS)
