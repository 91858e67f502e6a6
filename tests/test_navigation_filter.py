"""The navigation filter (fwjsb/sensors/ekf.py) in flight: it returns the truth from perfect sensors, its errors are
what its covariance says (NEES in the chi-square bands over 20 seeds), it has no GPS-delay lag, no roll bias in a
steady turn, learns the wind in an orbit, coasts through a GPS outage, and follows the estimator faults."""

import math

import numpy as np
import pytest

from fwjsb.core.errors import InputError
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import FlightLoop, run
from fwjsb.scenario.loader import load_scenario
from fwjsb.sensors.ekf import (
    N_STATES,
    FilterTuning,
    NavigationFilter,
    quat_exp,
    quat_from_euler,
    quat_log,
    quat_multiply,
)
from tools.nav_filter_table import anees_samples

CIRCLE = SCENARIO_DIR / "circle-r40-calm.yaml"
LINE = SCENARIO_DIR / "line-offset-30m.yaml"
WHITE_GPS = "sensors.overrides={gps_pos_tau_s: 0, gps_vel_tau_s: 0}"  # the filter models each noise as white


def fly(path, *sets):
    return run(load_scenario(path, list(sets)))


def test_with_perfect_sensors_the_estimate_is_the_truth_with_no_gps_delay_lag():
    """ArduPilot SITL's rates and its 100 ms GPS lag, every noise 0: what the law reads is the truth (the filter
    brings the delayed fusion horizon to the present), where the raw GPS position lags by 1.3 m."""
    sets = ["sensors={preset: ardupilot_sitl, scale: 0}", "duration_s=40"]
    for path in (CIRCLE, LINE):
        # after the start's own error (drawn from the filter's initial covariance: 0.5 deg, 0.5 m, and a gyro bias
        # error of 0.002 rad/s that the roll axis learns slowly, still 1e-4 rad of roll at 20-40 s) has gone
        df = fly(path, *sets).frame.query("t_s > 20")
        for name, tol in (("phi_rad", 2e-4), ("theta_rad", 2e-4), ("psi_rad", 2e-4), ("x_m", 0.01), ("y_m", 0.01),
                          ("h_m", 0.01), ("ground_speed_mps", 0.01), ("course_rad", 1e-4), ("gamma_rad", 1e-3),
                          ("p_rad_s", 1e-4), ("q_rad_s", 1e-4), ("r_rad_s", 1e-4)):
            assert (df[f"{name}_meas"] - df[name]).abs().max() < tol, (path.stem, name)
    raw = fly(CIRCLE, *sets, "sensors.estimator=fill_in").frame.query("t_s > 20")
    assert np.hypot(raw.x_m_meas - raw.x_m, raw.y_m_meas - raw.y_m).mean() > 1.0  # the raw GPS: delayed and held


# chi-square 95 % band of the sum of 20 NEES of 3 dof (60 dof), divided by 20
BAND_20_SEEDS = (40.482 / 20.0, 83.298 / 20.0)


@pytest.mark.parametrize("path, wind", [(CIRCLE, 0), (CIRCLE, 5), (LINE, 0), (LINE, 5)],
                         ids=["circle calm", "circle 5 m/s", "line calm", "line 5 m/s"])
def test_the_filter_is_consistent_its_nees_inside_the_chi_square_band_over_20_seeds(path, wind):
    """PX4 SIH's sensors with their GPS errors made white (the filter fuses each sample as independent; with SIH's
    Markov GPS the position NEES is ~5.5, docs/sensors.md). At least 85 % of the samples of each ANEES inside the 95 %
    band, and its time average inside too."""
    lo, hi = BAND_20_SEEDS
    a = anees_samples(path, [WHITE_GPS, f"environment.wind_ned_mps=[0, {wind}, 0]"])
    for i, name in enumerate(("attitude", "velocity", "position")):
        inside = np.mean((a[:, i] >= lo) & (a[:, i] <= hi))
        assert inside >= 0.85 and lo <= a[:, i].mean() <= hi, (name, inside, a[:, i].mean())


def test_no_roll_bias_above_half_a_degree_in_a_steady_30_degree_turn():
    """A 29 m circle at the design airspeed banks 30 deg (V^2 / (g tan 30 deg)); PX4 SIH's noisy IMU."""
    df = fly(CIRCLE, "sensors.preset=px4_sih", "path.radius_m=29", "duration_s=60").frame.query("t_s > 20")
    assert df.phi_rad.mean() == pytest.approx(math.radians(30.0), abs=math.radians(2.0))
    assert abs(math.degrees((df.phi_rad_meas - df.phi_rad).mean())) < 0.5


def test_the_wind_estimate_is_within_half_a_metre_per_second_after_one_orbit():
    """5 m/s from the west on the R = 40 m circle; the filter starts 1 m/s (1 sigma) off on each axis."""
    df = fly(CIRCLE, "sensors.preset=px4_sih", "environment.wind_ned_mps=[0, 5, 0]", "duration_s=60").frame
    orbit = 2 * math.pi * 40.0 / 12.87 + 5.0  # one orbit after the approach
    late = df[df.t_s > orbit]
    error = np.hypot(late.nav_wind_north_mps - 0.0, late.nav_wind_east_mps - 5.0)
    assert error.max() < 0.5


@pytest.mark.parametrize("path", [CIRCLE, LINE], ids=["circling", "straight"])
def test_the_filter_coasts_through_a_10_s_gps_outage_without_a_fault(path):
    sets = ["sensors={preset: px4_gazebo, events: [{kind: gps_outage, start_s: 20, duration_s: 10}]}",
            "duration_s=45"]
    flight = fly(path, *sets)
    df = flight.frame
    assert flight.metrics["fault"] is None and flight.status == "completed"
    drift = np.hypot(df.x_m_meas - df.x_m, df.y_m_meas - df.y_m)
    during = drift[(df.t_s > 20) & (df.t_s < 30)]
    assert during.max() < 5.0  # dead reckoning on the IMU, the airspeed and the wind estimate
    assert drift[df.t_s > 38].max() < 0.2  # and back on the GPS after it
    grown = df.nav_sd_pos_n_m[(df.t_s > 29) & (df.t_s < 30)].mean() / df.nav_sd_pos_n_m[df.t_s < 20].iloc[-1]
    assert grown > 3.0  # the covariance says it is coasting


@pytest.mark.parametrize("preset", ["px4_gazebo", "ardupilot_sitl"])
def test_a_gyro_bias_step_is_learned_by_the_bias_states(preset):
    """Also on ArduPilot's gyro, which has no bias of its own (the filter's bias walk is floored so that it can learn
    one: without the floor the step was never learnt, the gate then refused the GPS, and the estimate left)."""
    step = 0.02  # rad/s on the roll axis, from 10 s on
    event = "{kind: gyro_bias_step, start_s: 10, vector: [0.02, 0, 0]}"
    df = fly(LINE, f"sensors={{preset: {preset}, events: [{event}]}}", "duration_s=60").frame
    jump = df.imu_gyro_bias_x_rad_s[df.t_s >= 10].iloc[0] - df.imu_gyro_bias_x_rad_s[df.t_s < 10].iloc[-1]
    assert jump == pytest.approx(step, rel=0.01)  # the step (and one step of the bias's own random walk)
    late = df[df.t_s > 45]
    assert (late.nav_gyro_bias_x_rad_s - late.imu_gyro_bias_x_rad_s).abs().max() < 0.2 * step
    assert (late.p_rad_s_meas - late.p_rad_s).abs().mean() < 0.2 * step  # the law reads bias-corrected rates


def test_a_magnetometer_disturbance_is_gated_out_when_large_and_followed_then_forgotten_when_small():
    """px4_gazebo's magnetometer (3.7 mgauss per sample): 0.1 gauss across the nose is 27 sigma, refused by the
    innovation gate (EKF2's, 5 sigma), the heading unmoved; 8 mgauss passes the gate and pulls the heading off until
    it ends, the GPS velocity and the sideslip then bring it back."""
    def heading_error(vector):
        events = f"[{{kind: mag_disturbance, start_s: 15, duration_s: 10, vector: {vector}}}]"
        df = fly(LINE, f"sensors={{preset: px4_gazebo, events: {events}}}", "duration_s=50").frame
        e = np.degrees((df.psi_rad_meas - df.psi_rad).abs())
        return e[(df.t_s > 10) & (df.t_s < 15)].max(), e[(df.t_s > 20) & (df.t_s < 25)].max(), e[df.t_s > 45].max()

    before, during, after = heading_error("[0, 0.1, 0]")
    assert during < 2.0 * before + 0.1
    before, during, after = heading_error("[0, 0.008, 0]")
    assert during > 3.0 * before and after < during / 2.0


@pytest.mark.parametrize("preset", ["px4_sih", "px4_gazebo", "ardupilot_sitl"])
def test_each_presets_filter_errors_against_the_fill_in_guess(preset):
    """The fill-in's errors are fwjsb's judgement (0.5 deg slow + 0.1 deg white in roll and pitch, 2 deg + 0.2 deg in
    heading, the raw GPS); the filter's come from the preset's sensors (docs/sensors.md has the table). Its heading
    and position are far better on every preset; its roll is too on gazebo's and ArduPilot's IMUs, while PX4 SIH's
    (0.14 rad/s and 1.7 m/s^2 per sample) leaves it about where the guess is."""
    rms = {}
    for estimator in ("ekf", "fill_in"):
        df = fly(CIRCLE, f"sensors={{preset: {preset}, estimator: {estimator}}}", "duration_s=60").frame
        df = df[df.t_s > 20]
        rms[estimator] = {name: float(np.sqrt(((df[f"{name}_meas"] - df[name]) ** 2).mean()))
                          for name in ("phi_rad", "psi_rad", "x_m")}
    ekf, guess = rms["ekf"], rms["fill_in"]
    assert ekf["psi_rad"] < guess["psi_rad"] / 3 and ekf["x_m"] < guess["x_m"] / 3, rms
    if preset == "px4_sih":
        assert 0.5 < ekf["phi_rad"] / guess["phi_rad"] < 2.0, rms
    else:
        assert ekf["phi_rad"] < guess["phi_rad"] / 3, rms


def test_the_recorded_covariance_diagonal_is_the_filters():
    sc = load_scenario(CIRCLE, ["sensors.preset=px4_sih", "duration_s=2"])
    loop = FlightLoop(sc)
    loop.reset()
    while not loop.done:
        loop.step()
    flight = loop.finish()
    last = flight.frame.iloc[-1]
    sd = np.sqrt(np.diag(loop.sensors.filter.P))
    names = [c for c in flight.frame.columns if c.startswith("nav_sd_")]
    assert len(names) == N_STATES and np.allclose([last[c] for c in names], sd, rtol=0.5)


def test_bad_estimator_and_event_blocks_are_one_located_line():
    for sets, match in (
            (["sensors={preset: px4_sih, estimator: kalman}"], "sensors.estimator"),
            (["sensors={preset: none, estimator: ekf}"], "sensors.estimator: preset none reads the truth"),
            (["sensors={preset: px4_sih, events: [{kind: gps_jam, start_s: 1}]}"], r"sensors\.events\[0\]\.kind"),
            (["sensors={preset: px4_sih, events: [{kind: gps_outage}]}"], r"sensors\.events\[0\]\.start_s"),
            (["sensors={preset: px4_sih, events: [{kind: gyro_bias_step, start_s: 1, vector: [50, 0, 0]}]}"],
             "vector"),
            (["sensors={preset: px4_sih, events: [{kind: gps_outage, start_s: 1, duration_s: -2}]}"],
             r"sensors\.events\[0\]\.duration_s"),
            (["sensors={preset: px4_sih, overrides: {gps_delay_s: 10}}"],  # 400 steps of re-propagation a step
             "sensors.overrides.gps_delay_s: 10 s at 40 Hz is 400 guidance steps behind the present")):
        with pytest.raises(InputError, match=match):
            load_scenario(CIRCLE, sets)


def test_the_error_state_transition_is_the_jacobian_of_the_prediction():
    """F (ekf.py's docstring) against finite differences of the nominal propagation: each error-state direction
    perturbed by 1e-6, propagated, and its error against the unperturbed result taken in the filter's own terms
    (q = q_ref Exp(dtheta)). They agree to the second-order terms F leaves out (dt x the step's rotation and
    specific force: below 0.01 here)."""
    t = FilterTuning(gyro_noise_rad_sqrt_s=(0.01,) * 3, accel_noise_mps_sqrt_s=(0.1,) * 3,
                     gyro_bias_walk_rad_s_sqrt_s=1e-5, accel_bias_walk_mps2_sqrt_s=1e-4, wind_walk_mps_sqrt_s=0.05,
                     gps_pos_noise_m=0.1, gps_vel_noise_mps=0.1, gps_vel_down_noise_mps=0.1, baro_noise_m=0.1,
                     mag_noise_gauss=(0.01,) * 3, airspeed_noise_mps=0.1, beta_noise_rad=0.02, initial_tilt_rad=0.01,
                     initial_yaw_rad=0.03, initial_vel_mps=0.2, initial_pos_m=0.5, initial_gyro_bias_rad_s=1e-3,
                     initial_accel_bias_mps2=1e-2, initial_wind_mps=1.0)
    q, v, p = quat_from_euler(0.4, 0.1, 1.0), (10.0, 5.0, -1.0), (1.0, 2.0, -100.0)
    bg, ba = (0.001, -0.002, 0.003), (0.05, -0.02, 0.01)
    da, dv, dt = (0.02, -0.01, 0.03), (0.3, 0.1, -0.25), 0.025
    f = NavigationFilter(t, (0.3, 0.0, 0.1))
    f.reset(q, v, p, bg, ba, (1.0, 2.0))
    f.predict(da, dv, dt)
    q1, v1, p1 = NavigationFilter.propagate(q, v, p, bg, ba, da, dv, dt)[:3]
    eps, J = 1e-6, np.zeros((9, 15))
    for j in range(15):
        dx = np.zeros(15)
        dx[j] = eps
        q2, v2, p2 = NavigationFilter.propagate(
            quat_multiply(q, quat_exp(*dx[0:3])), tuple(np.add(v, dx[3:6])), tuple(np.add(p, dx[6:9])),
            tuple(np.add(bg, dx[9:12])), tuple(np.add(ba, dx[12:15])), da, dv, dt)[:3]
        dth = quat_log(quat_multiply((q1[0], -q1[1], -q1[2], -q1[3]), q2))
        J[:, j] = np.concatenate((dth, np.subtract(v2, v1), np.subtract(p2, p1))) / eps
    assert np.abs(J - f._F[:9, :15]).max() < 0.01


def test_after_an_outage_in_gusts_the_filter_resets_to_the_gps_instead_of_refusing_it_for_ever():
    """Light turbulence and a 10 s outage: dead reckoning drifts ~12 m, beyond the gate when the GPS returns; after
    5 s of refusals the filter resets position and velocity to the GPS (EKF2's behaviour), and tracks again."""
    df = fly(CIRCLE, "sensors={preset: px4_sih, events: [{kind: gps_outage, start_s: 5, duration_s: 10}]}",
             "environment={wind_ned_mps: [0, 3, 0], turbulence: light, seed: 1}", "duration_s=40").frame
    drift = np.hypot(df.x_m_meas - df.x_m, df.y_m_meas - df.y_m)
    assert df.nav_gps_resets.iloc[-1] >= 1 and drift[df.t_s > 25].max() < 0.5


def test_the_filter_flies_the_papers_point_mass_model_at_1_khz_on_a_200_hz_imu():
    """Guidance faster than PX4 SIH's IMU: each step gets one sample's noise (models.per_step_sigma); the flight is
    accepted and flies."""
    flight = fly(SCENARIO_DIR / "paper-sec4-reduced.yaml", "sensors.preset=px4_sih", "controller.mode=practical",
                 "duration_s=3")
    df = flight.frame
    assert flight.metrics["fault"] is None and np.isfinite(df.filter(like="nav_sd_").to_numpy()).all()
    assert np.hypot(df.x_m_meas - df.x_m, df.y_m_meas - df.y_m).iloc[-1] < 0.5
