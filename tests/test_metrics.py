"""Metrics on synthetic time series with known answers, and the Rerun pose convention."""

import math

import numpy as np
import pandas as pd
import pytest

from fwjsb.control.flores import flores_metrics
from fwjsb.evaluation.metrics import check_expectations, compute_metrics
from fwjsb.flight.recorder import COLUMNS
from fwjsb.outputs.viewer.flight_log import quaternions_enu_from_euler as _quaternions_enu_from_euler
from fwjsb.scenario.schema import ExpectSpec


def _frame(n=1000, dt=0.1, **columns):
    data = {c: np.zeros(n) for c in COLUMNS}
    data["t_s"] = np.arange(n) * dt
    data["airspeed_mps"] = np.full(n, 13.0)
    data["airspeed_ref_mps"] = np.full(n, 13.0)
    data["lyapunov_v"] = np.linspace(10.0, 0.0, n)
    data["cross_track_m"] = np.zeros(n)
    data["path_s_m"] = np.zeros(n)
    for name in ("e_s_m", "e_d_m"):
        data[name] = np.zeros(n)
    data.update(columns)
    return pd.DataFrame(data)


def test_path_speed_is_the_progress_along_the_path_after_the_window_unwrapped_on_a_closed_path():
    t = np.arange(1000) * 0.1  # 100 s
    s = np.where(t < 30.0, 0.0, 12.0 * (t - 30.0))  # still until 30 s, then 12 m/s along the path
    m = compute_metrics(_frame(path_s_m=s), 30.0, 0.8, 8.5, None, 0.0)
    assert m["path_speed_mps"] == pytest.approx(12.0)
    length = 2 * math.pi * 40.0  # the same run round a closed 251 m path: s wraps to 0 at each lap
    wrapped = compute_metrics(_frame(path_s_m=s % length), 30.0, 0.8, 8.5, None, 0.0, closed_length_m=length)
    assert wrapped["path_speed_mps"] == pytest.approx(12.0)
    backwards = compute_metrics(_frame(path_s_m=(-s) % length), 30.0, 0.8, 8.5, None, 0.0, closed_length_m=length)
    assert backwards["path_speed_mps"] == pytest.approx(-12.0)  # the wrong way round is negative
    assert math.isnan(compute_metrics(_frame(path_s_m=s), 200.0, 0.8, 8.5, None, 0.0)["path_speed_mps"])


def test_tracking_metrics_count_from_after_s_only():
    e_d = np.where(np.arange(1000) < 300, 10.0, 0.5 * np.sin(np.arange(1000)))
    m = compute_metrics(_frame(cross_track_m=e_d), after_s=30.0, bank_limit_rad=0.8, stall_speed_mps=8.5,
                        throttle_limits=(0.0, 1.0), wall_time_s=1.0)
    late = e_d[300:]
    assert m["cross_track_rms_m"] == pytest.approx(np.sqrt(np.mean(late**2)))
    assert m["cross_track_max_m"] == pytest.approx(np.max(np.abs(late)))
    assert m["settling_time_s"] == pytest.approx(30.0)
    assert m["steps"] == 1000 and m["sim_time_s"] == pytest.approx(100.0)


def test_saturation_fractions_and_stall_margin():
    phi_cmd = np.where(np.arange(1000) % 10 == 0, 0.8, 0.1)  # 10 % at the limit
    throttle = np.where(np.arange(1000) % 4 == 0, 1.0, 0.5)  # 25 % pinned
    v = np.full(1000, 13.0)
    v[500] = 10.2
    m = compute_metrics(_frame(phi_cmd_rad=phi_cmd, throttle=throttle, airspeed_mps=v), 0.0, 0.8, 8.5,
                        (0.0, 1.0), 0.0)
    assert m["bank_saturation_fraction"] == pytest.approx(0.1)
    assert m["throttle_saturation_fraction"] == pytest.approx(0.25)
    assert m["stall_margin_min"] == pytest.approx(10.2 / 8.5)
    assert m["airspeed_min_mps"] == pytest.approx(10.2)


def test_omega_switching_and_lyapunov_rise():
    omega = np.where(np.arange(1000) % 2 == 0, 20.0, -20.0)
    v = np.linspace(10.0, 0.0, 1000)
    v[600] = v[599] + 0.5  # one rise of 0.5 = 5 % of V(0)
    m = flores_metrics(_frame(omega_cmd_rad_s=omega, lyapunov_v=v), 0.0, 100.0)
    assert m["omega_sign_switches_per_s"] == pytest.approx((1000 - 50 - 1) / 95.0, rel=1e-3)
    assert m["omega_max_after_5s_rad_s"] == 20.0
    assert m["lyapunov_max_rise_fraction"] == pytest.approx(0.5 / 10.0)


def test_the_paper_laws_particle_errors_are_its_own_metrics_and_the_common_ones_read_the_geometry():
    """cross_track_* come from cross_track_m (the distance to the path's closest point), never from the law's e_d."""
    frame = _frame(cross_track_m=np.full(1000, 2.0), e_d_m=np.full(1000, 0.5), e_s_m=np.full(1000, -3.0))
    m = compute_metrics(frame, 0.0, 0.8, 8.5, None, 0.0)
    own = flores_metrics(frame, 0.0, m["sim_time_s"])
    assert m["cross_track_rms_m"] == 2.0 and "along_track_rms_m" not in m
    assert own["particle_cross_track_rms_m"] == 0.5 and own["along_track_max_m"] == 3.0


def test_control_effort_is_total_variation_per_second_and_altitude_rms_is_against_the_demand():
    n = 1000  # 100 s at 10 Hz
    throttle = np.where(np.arange(n) % 2 == 0, 0.6, 0.4)  # 999 steps of 0.2 in 100 s: 1.998 per second
    aileron = np.linspace(0.0, 0.5, n)  # one monotone sweep of 0.5: 0.005 per second
    h = np.full(n, 103.0)
    m = compute_metrics(_frame(throttle=throttle, aileron=aileron, h_m=h), 0.0, 0.8, 8.5, None, 0.0,
                        altitude_ref_m=np.full(n, 100.0))
    assert m["throttle_variation_per_s"] == pytest.approx(999 * 0.2 / 100.0)
    assert m["aileron_variation_per_s"] == pytest.approx(0.5 / 100.0)
    assert m["altitude_rms_m"] == pytest.approx(3.0)


def test_a_weave_is_the_amplitude_of_what_oscillates_faster_than_4_s_and_the_path_s_own_bank_is_not_one():
    """A 2.5 s bank oscillation of 6 deg on top of a 20 s swing of 25 deg (what a figure-eight asks of the bank) and a
    steady 10 deg: bank_weave_deg is the 6 deg; the cross-track's 0.3 m at 2 s beside a 1 m 30 s drift likewise.
    Counted from after_s on; a window shorter than one 4 s period, or a flight without a bank, has none."""
    from fwjsb.evaluation.metrics import WEAVE_PERIOD_MAX_S, weave_amplitude

    t = np.arange(2000) * 0.05  # 100 s at 20 Hz: whole periods of each sinusoid, so no leakage
    bank = np.radians(10.0 + 25.0 * np.sin(2 * np.pi * t / 20.0) + 6.0 * np.sin(2 * np.pi * t / 2.5))
    cross_track = 1.0 * np.sin(2 * np.pi * t / 25.0) + 0.3 * np.cos(2 * np.pi * t / 2.0)
    m = compute_metrics(_frame(2000, 0.05, phi_rad=bank, phi_cmd_rad=bank, cross_track_m=cross_track), 0.0, 0.8,
                        8.5, None, 0.0)
    assert m["bank_weave_deg"] == pytest.approx(6.0, rel=1e-9) and m["cross_track_weave_m"] == pytest.approx(0.3)
    calm = compute_metrics(_frame(2000, 0.05, phi_rad=np.radians(25.0 * np.sin(2 * np.pi * t / 20.0))), 0.0, 0.8,
                           8.5, None, 0.0)
    assert calm["bank_weave_deg"] == pytest.approx(0.0, abs=1e-9) and calm["cross_track_weave_m"] == 0.0
    burst = np.where(t < 10.0, 6.0 * np.sin(2 * np.pi * t / 2.5), 0.0)  # the weave for 10 s of the 100
    assert weave_amplitude(burst, 0.05) == pytest.approx(6.0 * np.sqrt(0.1), rel=0.05)  # diluted: sqrt(0.1) of it
    assert math.isnan(weave_amplitude(np.ones(int(WEAVE_PERIOD_MAX_S / 0.05) - 1), 0.05))
    assert math.isnan(weave_amplitude(np.array([0.0, np.nan, 0.0] * 50), 0.05))
    late = compute_metrics(_frame(2000, 0.05, cross_track_m=cross_track), 99.0, 0.8, 8.5, None, 0.0)
    assert math.isnan(late["cross_track_weave_m"])  # 1 s from after_s on: less than one 4 s period
    no_bank = compute_metrics(_frame(phi_cmd_rad=np.full(1000, np.nan)), 0.0, 0.8, 8.5, None, 0.0)
    assert math.isnan(no_bank["bank_weave_deg"])


def test_never_settling_is_nan_and_no_bank_is_nan():
    m = compute_metrics(_frame(cross_track_m=np.full(1000, 5.0), phi_cmd_rad=np.full(1000, np.nan)), 0.0, 0.8, 8.5,
                        None, 0.0)
    assert math.isnan(m["settling_time_s"]) and math.isnan(m["bank_saturation_fraction"])


def test_expectations_compare_bounds_and_the_fault():
    rows = check_expectations({"cross_track_rms_m": 0.4, "stall_margin_min": 1.1}, "stall",
                              ExpectSpec(max={"cross_track_rms_m": 0.5}, min={"stall_margin_min": 1.2}, fault=None))
    assert [r[3] for r in rows] == [True, False, False]


@pytest.mark.parametrize("psi_deg, forward_enu", [(0, (0, 1, 0)), (90, (1, 0, 0)), (180, (0, -1, 0)),
                                                  (-90, (-1, 0, 0)), (225, (-0.70710678, -0.70710678, 0))])
def test_airplane_pose_points_its_nose_along_the_heading(psi_deg, forward_enu):
    q = _quaternions_enu_from_euler(np.array([0.0]), np.array([0.0]), np.radians([psi_deg]))[0]
    x, y, z, w = q
    # rotate the body x axis (1, 0, 0) by q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(r @ [1.0, 0.0, 0.0], forward_enu, atol=1e-6)
    np.testing.assert_allclose(r @ [0.0, 0.0, 1.0], [0, 0, -1], atol=1e-6)  # body z (down) is ENU down


def test_airplane_pose_quaternions_reproduce_random_attitudes():
    """Against an independent construction: body -> NED is Rz(psi) Ry(theta) Rx(phi); NED -> ENU swaps x, y
    and flips z."""
    rng = np.random.default_rng(1)
    phi, theta, psi = rng.uniform(-3, 3, 200), rng.uniform(-1.5, 1.5, 200), rng.uniform(-3.2, 3.2, 200)
    q = _quaternions_enu_from_euler(phi, theta, psi).astype(float)
    ned_to_enu = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
    for (x, y, z, w), a, b, c in zip(q, phi, theta, psi, strict=True):
        rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
        rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
        expected = ned_to_enu @ rz @ ry @ rx
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(r, expected, atol=2e-6)


def test_the_metrics_counted_from_after_s_are_the_ones_nan_when_the_flight_ends_before_it():
    from fwjsb.evaluation.metrics import COUNTED_FROM_AFTER_S

    frame = _frame()  # 100 s, every column finite
    whole = compute_metrics(frame, 0.0, 0.8, 8.5, (0.0, 1.0), 0.0)
    ended_before = compute_metrics(frame, 100.0, 0.8, 8.5, (0.0, 1.0), 0.0)
    lost = {k for k, v in ended_before.items() if math.isfinite(whole[k]) and not math.isfinite(v)}
    assert lost == set(COUNTED_FROM_AFTER_S), sorted(lost ^ set(COUNTED_FROM_AFTER_S))
