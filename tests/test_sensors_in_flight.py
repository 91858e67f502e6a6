"""The sensor layer in flight: what the law reads is measured from the recorded columns (the truth unsuffixed, what
the law read as <field>_meas), against each preset's figures; `none` flies the truth bit for bit. The sensors'
own figures are read through the fill-in estimator (its fields are the raw samples); the navigation filter in
flight: tests/test_navigation_filter.py."""

import math

import numpy as np
import pytest

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.flight.recorder import MEASURED_COLUMNS
from fwjsb.scenario.loader import load_scenario
from fwjsb.sensors.presets import PRESETS

CALM = SCENARIO_DIR / "circle-r40-calm.yaml"
RAW = "sensors.estimator=fill_in"
WIND = SCENARIO_DIR / "circle-r40-wind-3mps.yaml"


def fly(path, *sets):
    return run(load_scenario(path, list(sets)))


def test_preset_none_flies_the_truth_bit_for_bit_and_records_no_measured_columns():
    plain, explicit = fly(CALM, "duration_s=20"), fly(CALM, "duration_s=20", "sensors={preset: none, scale: 2}")
    assert not set(MEASURED_COLUMNS) & set(plain.frame.columns)
    for name in plain.frame.columns:
        assert np.array_equal(plain.frame[name].to_numpy(), explicit.frame[name].to_numpy(), equal_nan=True), name


def test_the_pitot_noise_grows_as_the_airplane_slows_and_matches_the_preset():
    """PX4's SensorAirspeedSim: q + N(0, 1 Pa) at 8 Hz; V = sqrt(2 q / rho), so sigma_V = 1 Pa / (rho V)."""
    df = fly(CALM, "sensors.preset=px4_sih", RAW, "duration_s=120").frame
    err = (df.airspeed_mps_meas - df.airspeed_mps).to_numpy()[40:]
    v = df.airspeed_mps.to_numpy()[40:]
    expected = PRESETS["px4_sih"].pitot_noise_pa / (1.225 * v.mean())
    changes = np.count_nonzero(np.diff(df.airspeed_mps_meas.to_numpy()[40:]))
    assert np.std(err) == pytest.approx(expected, rel=0.25) and abs(np.mean(err)) < 0.3 * expected
    assert changes / (len(err) / 40.0) == pytest.approx(8.0, rel=0.05)  # samples per second: the 8 Hz pitot


def test_the_gps_is_the_truth_of_its_delay_ago_at_its_rate():
    """ardupilot_sitl: a perfect GPS position (SIM_GPS1_NOISE 0) at 5 Hz, 100 ms late: at each new sample the
    measured position is exactly the true one 4 guidance steps (0.1 s at 40 Hz) earlier."""
    df = fly(CALM, "sensors.preset=ardupilot_sitl", RAW, "duration_s=20").frame
    x_meas, x_true = df.x_m_meas.to_numpy(), df.x_m.to_numpy()
    new = np.nonzero(np.diff(x_meas))[0] + 1
    assert len(new) == pytest.approx(20 * 5, abs=2)
    assert np.array_equal(x_meas[new[new >= 4]], x_true[new[new >= 4] - 4])


def test_gyro_noise_per_axis_matches_px4_sih():
    """sih.cpp's per-sample noise at its 200 Hz, as the mean of the 5 samples of each 40 Hz step."""
    df = fly(CALM, "sensors.preset=px4_sih", RAW, "duration_s=60").frame.iloc[1:]
    for axis, col in zip("xyz", ("p_rad_s", "q_rad_s", "r_rad_s"), strict=True):
        err = (df[f"{col}_meas"] - df[col]).to_numpy()
        sigma = getattr(PRESETS["px4_sih"], f"gyro_noise_{axis}_rad_s") / math.sqrt(200.0 / 40.0)
        assert np.std(err) == pytest.approx(sigma, rel=0.08) and abs(np.mean(err)) < 0.1 * sigma


@pytest.mark.parametrize("path", [CALM, WIND], ids=["calm", "wind 3 m/s"])
def test_the_alpha_estimate_is_jsbsims_alpha_with_perfect_sensors(path):
    """ArduPlane's atan(vz / vx) of the body-frame (GPS velocity - wind), held at 20 Hz: with no noise and no delay
    it follows JSBSim's aerodynamic alpha, in calm air and in wind (within what 50 ms of holding moves it)."""
    df = fly(path, "sensors={preset: ardupilot_sitl, scale: 0, overrides: {gps_delay_s: 0, gps_rate_hz: 1000}}",
             RAW, "duration_s=60").frame.iloc[40:]
    err = np.degrees(df.alpha_rad_meas - df.alpha_rad).abs()
    assert err.max() < 0.15 and err.mean() < 0.05


def test_sensors_are_seeded():
    a = fly(CALM, "sensors.preset=px4_gazebo", "duration_s=10").frame
    b = fly(CALM, "sensors.preset=px4_gazebo", "duration_s=10").frame
    c = fly(CALM, "sensors.preset=px4_gazebo", "sensors.seed=7", "duration_s=10").frame
    assert np.array_equal(a.x_m_meas, b.x_m_meas) and np.array_equal(a.x_m, b.x_m)
    assert not np.array_equal(a.x_m_meas, c.x_m_meas)


def test_every_law_flies_on_measured_states():
    for law in ("{law: flores, mode: practical}", "{law: l1_tecs}", "{law: npfg_tecs}"):
        m = fly(WIND, f"controller={law}", "sensors.preset=ardupilot_sitl").metrics
        assert m["fault"] is None and m["cross_track_rms_m"] < 1.0 and not math.isnan(m["cross_track_rms_m"])


def test_the_inner_loops_fly_on_the_estimate_the_same_in_python_and_inside_jsbsim():
    """The loops read the truth plus the estimate's and the gyros' error of the last guidance step: the same series
    from the Python loops and from the loops inside JSBSim, as without sensors (tests/test_inner_loops_fcs.py)."""
    sets = ["sensors.preset=px4_gazebo", "duration_s=20"]
    py = fly(WIND, *sets, "controller.inner_loops=python").frame
    fcs = fly(WIND, *sets, "controller.inner_loops=jsbsim").frame
    for name in ("phi_rad", "theta_rad", "aileron", "elevator", "x_m", "phi_rad_meas"):
        np.testing.assert_allclose(py[name], fcs[name], rtol=0, atol=1e-9, err_msg=name)


def test_a_bank_estimate_error_is_flown_as_a_bank_error():
    """With the attitude estimate 0.05 rad off in bank (a slow error that barely moves in 20 s), the roll loop holds
    the estimate on the command: the true bank sits off the command by that error."""
    sets = ["sensors={scale: 1, overrides: {attitude_error_sigma_rad: 0.05, attitude_error_tau_s: 1.0e6}}",
            "sensors.seed=3", RAW, "duration_s=20", "path.radius_m=60"]
    df = fly(CALM, *sets).frame.iloc[400:]
    error = (df.phi_rad_meas - df.phi_rad).to_numpy()
    flown_minus_cmd = (df.phi_rad - df.phi_cmd_rad).to_numpy()
    assert abs(error.mean()) > 0.01  # the draw is a visible error
    assert np.mean(flown_minus_cmd) == pytest.approx(-error.mean(), abs=0.25 * abs(error.mean()))


def test_the_barometer_noise_and_rate_match_the_preset():
    """ArduPilot SITL's baro: SIM_BARO_RND 0.2 m uniform (sigma 0.2 / sqrt 3) at 100 Hz: every 40 Hz guidance step."""
    df = fly(CALM, "sensors.preset=ardupilot_sitl", RAW, "duration_s=120").frame
    err = (df.h_m_meas - df.h_m).to_numpy()
    sigma = PRESETS["ardupilot_sitl"].baro_noise_m
    assert np.std(err) == pytest.approx(sigma, rel=0.08) and abs(np.mean(err)) < 0.1 * sigma
    assert np.count_nonzero(np.diff(df.h_m_meas.to_numpy())) == len(err) - 1  # a new reading every step
