"""A scenario flies what it says, and every metric means what its name says (issue 12): path ends, skipped legs,
turns the airplane cannot hold, settling, `check --out`, power and energy, the weather's wind convention, and the
paper's Lyapunov function and disturbance against values computed by hand from its equations."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from support.waiting import HANG_S

from fwjsb.evaluation.metrics import band_metrics
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario, scenario_from_data

PRACTICAL = {"controller": {"mode": "practical"}, "references": {"gamma_deg": 0, "altitude_hold_m": 100}}


def fwjsb(*args):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, timeout=HANG_S)


def scenario(**keys):
    return scenario_from_data({"name": "t", **PRACTICAL, **keys})


# --- paths end -------------------------------------------------------------------------------------------
def test_a_polyline_ends_with_path_complete_at_its_last_waypoint():
    sc = scenario(duration_s=300, initial={"x_m": 0, "y_m": -20, "s0_m": 0},
                  path={"type": "waypoints", "points_m": [[0, 0], [300, 0], [300, 300]], "fillet_radius_m": 50})
    flight = run(sc)
    assert flight.status == "path_complete", flight.status
    end = flight.path.length_m
    assert flight.frame.s_m.iloc[-1] >= end and flight.frame.s_m.iloc[-2] < end + 1.0
    t_end = flight.metrics["path_complete_t_s"]
    assert t_end == pytest.approx(end / flight.airspeed_ref_mps, rel=0.1)  # flown at about v_d
    last = flight.frame.iloc[-1]
    assert math.hypot(last.x_m - 300, last.y_m - 300) < 20  # it stopped at the last waypoint, not 800 m past it


def test_a_line_ends_at_its_length():
    sc = scenario(duration_s=120, initial={"x_m": 0, "y_m": -30, "s0_m": 0},
                  path={"type": "line", "heading_deg": 0, "length_m": 400})
    flight = run(sc)
    assert flight.status == "path_complete" and flight.frame.x_m.iloc[-1] == pytest.approx(400, abs=15)


def test_a_closed_path_loops_instead():
    flight = run(scenario(duration_s=40, initial={"x_m": 0, "y_m": -40, "s0_m": None},
                          path={"type": "circle", "radius_m": 40}))
    assert flight.status == "completed" and flight.frame.s_m.iloc[-1] > flight.path.length_m


def test_a_start_past_the_end_of_an_open_path_is_refused(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: t\ninitial: {s0_m: 500}\npath: {type: line, length_m: 400}\n")
    r = fwjsb("validate", str(f))
    assert r.returncode == 2 and "initial.s0_m: 500 m is at or past the end of the path" in r.stderr


def test_a_closest_point_start_at_an_open_paths_end_is_refused(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: t\ninitial: {x_m: 50, y_m: 0, s0_m: null}\npath: {type: line, length_m: 10}\n")
    r = fwjsb("validate", str(f))
    assert r.returncode == 2
    assert "initial.s0_m: null starts at the closest point of the path to initial x, y, which is its end" in r.stderr


def test_legs_are_counted_through_a_waypoint_the_path_goes_straight_through(tmp_path):
    from fwjsb.core.paths import Waypoints

    w = Waypoints(((0, 0), (300, 0), (600, 0), (600, 300), (900, 300)), 40.0)
    assert [w.leg_of(w.closest_s(x, y))[0] for x, y in ((150, 0), (450, 0), (600, 150), (800, 300))] == [1, 2, 3, 4]
    f = tmp_path / "s.yaml"
    f.write_text("name: legs\ninitial: {x_m: 800, y_m: 305, s0_m: null}\n"
                 "path: {type: waypoints, points_m: [[0, 0], [300, 0], [600, 0], [600, 300], [900, 300]]}\n")
    assert "on leg 4 of 4: legs 1-3 are never flown" in fwjsb("validate", str(f)).stderr


def test_a_path_complete_flight_lasts_until_its_last_row():
    sc = scenario(duration_s=60, initial={"x_m": 0, "y_m": 0, "s0_m": 0},
                  path={"type": "line", "heading_deg": 0, "length_m": 20})
    flight = run(sc)
    assert flight.status == "path_complete"
    assert flight.metrics["sim_time_s"] == pytest.approx(flight.metrics["path_complete_t_s"] - flight.frame.t_s[0])


def test_energy_counts_what_the_battery_gives_not_what_a_braking_motor_would_return():
    flight = run(scenario(duration_s=20, initial={"x_m": 0, "y_m": 0, "s0_m": 0, "airspeed_mps": 25},
                          path={"type": "line", "heading_deg": 0, "length_m": 2000}))
    df = flight.frame
    assert df.power_w.min() < 0  # too fast: the throttle is cut and the propeller drives the motor
    drawn = np.maximum(df.power_w.to_numpy(), 0.0)
    t = df.t_s.to_numpy()
    expected = float(np.sum(0.5 * (drawn[1:] + drawn[:-1]) * np.diff(t))) / 3600.0
    assert flight.metrics["energy_wh"] == pytest.approx(expected) and expected > 0


def test_a_closest_point_start_near_a_later_leg_is_warned(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: legs\ninitial: {x_m: 590, y_m: 600, s0_m: null}\n"
                 "path: {type: waypoints, points_m: [[0, 0], [300, 0], [300, 300], [600, 300], [600, 900]]}\n")
    r = fwjsb("validate", str(f))
    assert r.returncode == 0
    assert "on leg 4 of 4: legs 1-3 are never flown" in r.stderr, r.stderr


# --- turns the airplane cannot hold ----------------------------------------------------------------------------
@pytest.mark.parametrize("path, radius", [("{type: circle, radius_m: 12}", "12.0"),
                                          ("{type: figure_eight, half_length_m: 48}", "10.0")])
def test_an_infeasible_turn_is_warned_by_validate_and_reported_by_check(tmp_path, path, radius):
    f = tmp_path / "s.yaml"
    f.write_text(f"name: tight\nduration_s: 3\ncontroller: {{mode: practical}}\npath: {path}\n")
    r = fwjsb("validate", str(f))
    assert r.returncode == 0 and f"turns with radius {radius} m" in r.stderr and "tighter than the airplane" in r.stderr
    r = fwjsb("check", str(f))
    assert "INFEASIBLE: path: turns with radius" in r.stdout and "1 scenario(s) ask for a turn tighter" in r.stdout


def test_a_circle_too_tight_only_in_wind_is_warned_with_the_ground_speed():
    from fwjsb.scenario.feasibility import infeasible_turn

    calm = scenario(path={"type": "circle", "radius_m": 25})
    windy = scenario(path={"type": "circle", "radius_m": 25}, environment={"wind": {"speed_mps": 4, "from_deg": 90}})
    assert infeasible_turn(calm, 12.87) is None
    message = infeasible_turn(windy, 12.87)
    assert "ground speed up to 16.9 m/s in 4 m/s of wind" in message and "29.0 m" in message, message


def test_every_shipped_scenario_is_feasible():
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.references import design_airspeed_mps
    from fwjsb.core.resources import scenario_files
    from fwjsb.scenario.feasibility import infeasible_turn

    for f in scenario_files():
        sc = load_scenario(f)
        assert infeasible_turn(sc, design_airspeed_mps(sc, load_airframe(sc.aircraft))) is None, f.name


# --- settling -------------------------------------------------------------------------------------------------
def test_settling_on_a_gusty_flight_keeps_the_definition_and_adds_what_gusts_need():
    t = np.arange(0, 120, 0.025)
    error = 20.0 * np.exp(-t / 1.5)  # inside 2 m from t = 1.5 ln 10 = 3.45 s
    gusts = (np.abs(t - 60) < 0.5) | (np.abs(t - 100) < 0.25)  # two short excursions to 3 m
    error = np.where(gusts, 3.0, error)
    m = band_metrics(t, error, 2.0, after_s=30.0)
    assert m["band_entry_time_s"] == pytest.approx(1.5 * math.log(10), abs=0.03)
    assert m["settling_time_s"] == pytest.approx(100.25, abs=0.03)  # the last exit: settling, as defined
    assert m["band_excursions"] == 2
    assert m["time_in_band_fraction"] == pytest.approx(1 - 1.5 / 90, abs=0.002)
    wide = band_metrics(t, error, 5.0, after_s=30.0)  # the band is the scenario's
    assert wide["settling_time_s"] == pytest.approx(1.5 * math.log(4), abs=0.03) and wide["band_excursions"] == 0
    never = band_metrics(t, np.full(len(t), 3.0), 2.0, 30.0)
    assert math.isnan(never["settling_time_s"]) and math.isnan(never["band_entry_time_s"])


def test_a_turbulent_flight_reports_its_band_metrics():
    flight = run(load_scenario("scenarios/circle-r40-wind-3mps-turbulence-seed1.yaml",
                               ["duration_s=60", "expect.settle_band_m=1.0"]))
    m = flight.metrics
    assert m["settle_band_m"] == 1.0 and m["band_entry_time_s"] < m["settling_time_s"] <= 60.0
    assert 0.0 < m["time_in_band_fraction"] <= 1.0


# --- check --out -------------------------------------------------------------------------------------------------
def test_check_keeps_what_it_flew_with_out(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: kept\nduration_s: 3\ncontroller: {mode: practical}\npath: {type: circle, radius_m: 40}\n"
                 "initial: {x_m: 0, y_m: -40, s0_m: null}\nexpect: {after_s: 0, max: {cross_track_max_m: 0.001}}\n")
    r = fwjsb("check", str(f), "--out", str(tmp_path / "kept"), "--no-rrd")
    assert r.returncode == 1 and "MISS" in r.stdout
    assert len(pd.read_parquet(tmp_path / "kept" / "timeseries.parquet")) == 120
    assert not (tmp_path / "kept" / "flight.rrd").exists()


# --- power, current, energy, load factor ----------------------------------------------------------------------------
def test_power_current_rpm_and_load_factor_are_recorded_and_energy_is_their_integral():
    from fwjsb.airframe.model import load_airframe

    flight = run(scenario(duration_s=30, initial={"x_m": 0, "y_m": -40, "s0_m": None},
                          path={"type": "circle", "radius_m": 40}))
    df, m = flight.frame, flight.metrics
    late = df[df.t_s > 10]
    max_volts = load_airframe("uav3kg").motor.max_volts
    np.testing.assert_allclose(late.power_w, late.throttle * max_volts * late.current_a, rtol=0.02)
    assert 30 < late.power_w.mean() < 200 and 3000 < late.propeller_rpm.mean() < 9000
    bank = math.atan(flight.airspeed_ref_mps ** 2 / (9.80665 * 40))  # the steady turn's bank
    assert late.load_factor.mean() == pytest.approx(1 / math.cos(bank), rel=0.03)
    assert m["energy_wh"] == pytest.approx(df.power_w.mean() * 30 / 3600, rel=0.02)
    assert m["load_factor_max"] >= late.load_factor.max()


def test_the_point_mass_plant_records_its_load_factor_and_no_motor():
    flight = run(load_scenario("scenarios/paper-sec4-reduced.yaml", ["duration_s=5"]))
    late = flight.frame[flight.frame.t_s > 3]
    assert late.power_w.isna().all() and math.isnan(flight.metrics["energy_wh"])
    # a steady climb: L = m g cos(gamma) - T sin(alpha), so L / (m g) is a little below cos(gamma)
    expected = np.cos(late.gamma_rad) - late.thrust_n * np.sin(late.alpha_rad) / (3.0 * 9.80665)
    np.testing.assert_allclose(late.load_factor, expected, atol=2e-3)


# --- the weather's wind --------------------------------------------------------------------------------------------
def test_wind_from_the_west_flies_the_same_flight_as_the_vector_blowing_east():
    vector = load_scenario("scenarios/circle-r40-wind-3mps.yaml", ["duration_s=20"])
    weather = load_scenario("scenarios/circle-r40-wind-3mps.yaml",
                            ["duration_s=20", "environment.wind_ned_mps=[0, 0, 0]",
                             "environment.wind={speed_mps: 3, from_deg: 270}"])
    assert weather.environment.wind_vector_ned_mps == (0.0, 3.0, 0.0)
    a, b = run(vector), run(weather)
    pd.testing.assert_frame_equal(a.frame, b.frame)
    assert b.metrics["wind_from_deg"] == pytest.approx(270.0) and b.metrics["wind_to_ned_mps"] == [0.0, 3.0, 0.0]


def test_giving_the_wind_twice_is_refused(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: t\npath: {type: circle}\nenvironment:\n  wind_ned_mps: [0, 3, 0]\n"
                 "  wind: {speed_mps: 3, from_deg: 270}\n")
    r = fwjsb("validate", str(f))
    assert r.returncode == 2 and "environment.wind: give the wind once" in r.stderr


# --- fwjsb list ----------------------------------------------------------------------------------------------------
def test_list_aligns_every_name():
    r = fwjsb("list")
    rows = [line for line in r.stdout.splitlines() if line.startswith("  ") and ".yaml" in line]
    columns = {line.index(" jsbsim ") if " jsbsim " in line else line.index(" reduced ") for line in rows}
    assert len(rows) >= 14 and len(columns) == 1, r.stdout


# --- the paper's Lyapunov function and disturbance, by hand ---------------------------------------------------
def test_p_matrix_solves_the_lyapunov_equation_as_computed_by_hand():
    """A~ = [[0, 1], [-10, -5]] (k_theta1 = 10, k_theta2 = 5, Sec. IV), Q = I. Writing P = [[a, b], [b, c]],
    P A~ + A~' P = [[-20 b, a - 5 b - 10 c], [a - 5 b - 10 c, 2 b - 10 c]] = -I gives b = 0.05, c = 0.11,
    a = 5 b + 10 c = 1.35."""
    from fwjsb.control.lyapunov import pitch_lyapunov_matrix

    np.testing.assert_allclose(pitch_lyapunov_matrix(10.0, 5.0), [[1.35, 0.05], [0.05, 0.11]], atol=1e-12)


def test_v_is_assembled_as_the_paper_writes_it():
    """V = 1/2 v~^2 + 1/2 gamma~^2 + theta~' P theta~ + 1/2 e_s^2 + 1/2 e_d^2 + 1/2 (psi~ - delta(e_d))^2 (eq. sum_v2),
    delta(e_d) = -psi_a tanh(k_delta e_d), at a state chosen so that every term is non-zero."""
    from fwjsb.control.flores import TanhApproach
    from fwjsb.control.lyapunov import lyapunov_terms

    psi_a, k_delta = math.pi / 2.1, 0.5
    delta = TanhApproach(psi_a, k_delta).value(-1.0)
    assert delta == pytest.approx(psi_a * math.tanh(0.5))  # e_d delta(e_d) <= 0
    # by hand: theta~' P theta~ = 1.35 (0.2)^2 + 2 (0.05)(0.2)(-0.3) + 0.11 (-0.3)^2 = 0.054 - 0.006 + 0.0099
    pitch = 0.0579
    heading = 0.5 * (0.5 - delta) ** 2
    expected = [0.5 * 1.0, 0.5 * 0.01, pitch, 0.5 * 4.0, 0.5 * 1.0, heading]
    got = lyapunov_terms(1.0, 0.1, 0.2, -0.3, 2.0, -1.0, 0.5, delta, (1.35, 0.05, 0.11))
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert sum(got) == pytest.approx(0.5 + 0.005 + 0.0579 + 2.0 + 0.5 + heading)


def test_the_heading_disturbance_is_the_papers_sine():
    """Sec. IV: a sinusoidal disturbance on psi of amplitude 20 and frequency 0.5 rad/s, 20 sin(0.5 t)."""
    from fwjsb.plants.reduced import HeadingDisturbance

    d = HeadingDisturbance(20.0, 0.5)
    assert d(0.0) == 0.0  # a cosine would give 20
    assert d(math.pi) == pytest.approx(20.0) and d(3 * math.pi) == pytest.approx(-20.0)
    sc = load_scenario("scenarios/paper-sec4-reduced-disturbed.yaml")
    assert (sc.environment.psi_disturbance_amplitude, sc.environment.psi_disturbance_frequency_rad_s) == (20.0, 0.5)


@pytest.mark.parametrize("sets", [[], ["uncertainty.drag_scale=0.8", "uncertainty.mass_scale=0.9"],
                                  ["environment.wind_ned_mps=[0, -4, 0]"], ["environment.wind_ned_mps=[3, 3, 0]"],
                                  ["environment.wind_ned_mps=[0, 0, 0]"], ["environment.wind_ned_mps=[0, 0, 1]"],
                                  ["environment.wind_ned_mps=[0, 0, 0]", "initial.heading_deg=270"]],
                         ids=["from the west", "from the west, uncertain airframe", "from the east", "from the SW",
                              "calm", "vertical only", "calm, flying west"])
def test_the_turbulence_is_aligned_with_the_wind_it_blows_in(sets):
    """JSBSim orients its Dryden turbulence along the steady wind's heading (FGWinds' psiw), which it works out only
    while the wind has a north component: a wind straight from the west once flew with the heading its initial-condition
    writes left, 180 deg on the uncertain airplane (its turbulence turned by 90 deg). The adapter sets it."""
    from fwjsb.flight.loop import FlightLoop

    loop = FlightLoop(load_scenario("fwjsb/scenarios/circle-r40-wind-3mps-turbulence-seed1.yaml",
                                    ["duration_s=1", *sets]))
    loop.reset()
    from fwjsb.plants.jsbsim.adapter import FT_TO_M

    n = loop.plant.nodes
    wind = loop.scenario.environment.wind_vector_ned_mps
    heading = math.atan2(wind[1], wind[0]) % (2 * math.pi) if any(wind[:2]) else 0.0  # 0: calm air's (no noise's)
    assert [node.get_double_value() for node in (n.wind_north, n.wind_east, n.wind_down)] == [w / FT_TO_M for w in wind]
    assert n.wind_heading.get_double_value() == heading
    loop.step()
    assert n.wind_heading.get_double_value() == pytest.approx(heading)


def test_setting_the_winds_heading_keeps_the_wind_as_given():
    """Writing JSBSim's wind heading rewrites its wind from the magnitude, with no down component (FGWinds::SetWindPsi):
    the adapter writes the heading before the wind's three components."""
    from fwjsb.flight.loop import FlightLoop
    from fwjsb.plants.jsbsim.adapter import FT_TO_M

    loop = FlightLoop(load_scenario("fwjsb/scenarios/circle-r40-wind-3mps-turbulence-seed1.yaml",
                                    ["duration_s=1", "environment.wind_ned_mps=[0, 3, 1]"]))
    loop.reset()
    n = loop.plant.nodes
    assert [node.get_double_value() * FT_TO_M for node in (n.wind_north, n.wind_east, n.wind_down)] == \
        pytest.approx([0.0, 3.0, 1.0], abs=1e-12)
    assert n.wind_north.get_double_value() == 0.0
