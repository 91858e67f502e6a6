"""The autopilots' laws fly the 6-DOF airplane: the bounds of the issue with the retuned gains, the retune is
what its search picks, and `fwjsb compare` flies every law on the same scenarios."""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from fwjsb.control import baselines
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

LAWS = ("l1_tecs", "npfg_tecs")
ONE_ORBIT_S = 2 * math.pi * 40.0 / 12.9  # the R = 40 m circle at the cruise airspeed: 19.5 s


def fly(name, law, *sets):
    return run(load_scenario(SCENARIO_DIR / f"{name}.yaml", [f"controller={{law: {law}}}", *sets]))


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_holds_the_calm_circle_within_2_m_rms_after_one_orbit(law):
    m = fly("circle-r40-calm", law, f"expect.after_s={ONE_ORBIT_S}").metrics
    assert m["fault"] is None and m["cross_track_rms_m"] <= 2.0, m["cross_track_rms_m"]
    assert m["altitude_rms_m"] < 0.5 and m["airspeed_rms_mps"] < 0.5  # TECS holds height and speed together


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_settles_on_the_line_from_30_m_within_2_m(law):
    flight = fly("line-offset-30m", law)
    m = flight.metrics
    assert m["fault"] is None and m["settling_time_s"] < 20.0, m["settling_time_s"]  # and stays in the band
    assert abs(flight.frame.cross_track_m.iloc[0]) == pytest.approx(30.0)


@pytest.mark.parametrize("law", LAWS)
def test_each_baseline_flies_the_3_mps_wind_circle_without_a_fault(law):
    m = fly("circle-r40-wind-3mps", law).metrics
    assert m["fault"] is None and m["status"] == "completed"
    assert m["cross_track_rms_m"] < 2.0


def test_the_bank_command_turns_towards_the_path_on_both_sides():
    """Left of a northbound line the lateral acceleration and the bank are to the right (> 0), and the reverse."""
    for y0, sign in ((-30.0, 1.0), (30.0, -1.0)):
        for law in LAWS:
            sets = [f"initial.y_m={y0}", "initial.heading_deg=0", "duration_s=1"]
            df = fly("line-offset-30m", law, *sets).frame
            assert sign * df.lateral_accel_cmd_mps2.iloc[0] > 0 and sign * df.phi_cmd_rad.iloc[1] > 0, (law, y0)


def test_the_retuned_periods_are_what_the_search_on_the_calm_circle_picks():
    from tools.retune_baselines import search

    assert search("l1_tecs")[1] == baselines.RETUNED_L1_PERIOD_S
    assert search("npfg_tecs")[1] == baselines.RETUNED_NPFG_PERIOD_S


def test_published_tuning_is_the_autopilots_defaults():
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: l1_tecs, tuning: published}"])
    assert baselines.l1_params(sc).period_s == 17.0 and baselines.l1_params(sc).damping == 0.75
    tecs = baselines.tecs_params(sc, None, 12.9)
    assert (tecs.time_const_s, tecs.throttle_cruise, tecs.climb_max_mps, tecs.sink_min_mps) == (5.0, 0.45, 5.0, 2.0)
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs, tuning: published}"])
    npfg = baselines.npfg_params(sc, None, 12.9)
    assert (npfg.period_s, npfg.damping, npfg.roll_time_constant_s) == (10.0, 0.7, 0.5)


def test_the_airframe_figures_are_this_airplanes(airframe, design_airspeed):
    """TRIM_THROTTLE, TECS_CLMB_MAX and TECS_SINK_MIN from the energy balance at cruise; NPFG_ROLL_TC the bank loop's
    2 zeta / w = 0.316 s."""
    fig = baselines.airframe_figures(airframe, design_airspeed)
    assert 0.4 < fig["throttle_cruise"] < 0.6 and 0.3 < fig["sink_min_mps"] < 2.0 and 4.0 < fig["climb_max_mps"] < 8.0
    assert baselines.roll_time_constant_s() == pytest.approx(2 * 1.26 / 7.98)


def test_the_wind_the_autopilots_estimate_is_the_true_wind_in_a_banked_turn():
    """Ground velocity minus the air velocity rotated by the attitude: no false wind from alpha sin(phi) in a bank."""
    flight = fly("circle-r40-wind-6mps", "npfg_tecs", "duration_s=40")
    df = flight.frame.iloc[400:]  # after 10 s, in the turn
    from fwjsb.core.states import ReducedState
    from fwjsb.flight.recorder import STATE_COLUMNS

    wind = flight.scenario.environment.wind_vector_ned_mps
    for row in df.iloc[::80].itertuples(index=False):
        st = ReducedState(*(getattr(row, c) for c in STATE_COLUMNS))
        va = baselines.air_velocity_ne(st)
        vg = (st.ground_speed_mps * math.cos(st.course_rad), st.ground_speed_mps * math.sin(st.course_rad))
        assert abs(st.phi_rad) > math.radians(5)
        assert vg[0] - va[0] == pytest.approx(wind[0], abs=0.05) and vg[1] - va[1] == pytest.approx(wind[1], abs=0.05)


def test_fwjsb_compare_flies_three_laws_on_three_scenarios(tmp_path):
    out = tmp_path / "cmp"
    files = [str(SCENARIO_DIR / f"{n}.yaml") for n in ("circle-r40-calm", "line-offset-30m", "circle-r40-wind-3mps")]
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "compare", *files, "--laws", "flores,l1_tecs,npfg_tecs",
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    df = pd.read_parquet(out / "comparison.parquet")
    assert len(df) == 9 and set(df.law) == {"flores", "l1_tecs", "npfg_tecs"}
    assert df.fault.isna().all()  # null, as in metrics.json
    assert (out / "comparison.rrd").stat().st_size > 0 and (out / "circle-r40-calm.png").is_file()
    from rerun.chunk import RrdReader

    entities = {c.entity_path for c in RrdReader(str(out / "comparison.rrd")).stream().collect().stream()}
    for law in ("flores", "l1_tecs", "npfg_tecs"):  # one entity tree per law, on one recording
        assert f"/circle-r40-calm/{law}/world/airplane" in entities
        assert f"/circle-r40-calm/{law}/telemetry/cross_track" in entities
    assert "| circle-r40-calm | l1_tecs, retuned, mission |" in (out / "comparison.md").read_text()


def test_compare_refuses_an_unknown_law_before_flying(tmp_path):
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "compare", str(SCENARIO_DIR / "circle-r40-calm.yaml"),
                        "--laws", "flores,px4", "--out", str(tmp_path / "c")], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--laws: unknown law 'px4'" in r.stderr
    assert not (tmp_path / "c").exists()


def test_compare_sends_a_controller_key_to_the_laws_that_have_it_and_refuses_to_change_the_law(tmp_path):
    from fwjsb.core.errors import InputError
    from fwjsb.studies import compare

    f = SCENARIO_DIR / "circle-r40-calm.yaml"
    plan = compare.plan_flights([f], ["flores", "l1_tecs"], ["controller.gains.l1_period_s=5"])
    assert [sc.controller.law for _, _, sc in plan] == ["flores", "l1_tecs"]
    assert plan[1][2].controller.gains.l1_period_s == 5.0
    with pytest.raises(InputError, match="compare chooses each flight's law"):
        compare.plan_flights([f], ["flores"], ["controller={law: npfg_tecs}"])
    with pytest.raises(InputError, match="no law of flores has this key"):
        compare.plan_flights([f], ["flores"], ["controller.gains.l1_period_s=5"])
    with pytest.raises(InputError, match="--laws l1_tecs: .*flies on plant: jsbsim only"):
        compare.plan_flights([SCENARIO_DIR / "paper-sec4-reduced.yaml"], ["l1_tecs"], [])


def test_compare_flies_every_law_on_the_roll_loop_the_file_sets_and_the_table_names_it(tmp_path):
    """A file whose own law (flores) sets controller.roll_time_constant_s: 0.5: l1_tecs and npfg_tecs fly the bank
    loop designed for 0.5 s too, and every row of the table says '0.5 s'; without it every law flies fwjsb's own."""
    from fwjsb.studies import compare

    laws = ["flores", "l1_tecs", "npfg_tecs"]
    f = tmp_path / "circle-r40-calm-roll-0.5.yaml"
    text = (SCENARIO_DIR / "circle-r40-calm.yaml").read_text()
    assert "controller: {mode: practical}" in text
    f.write_text(text.replace("{mode: practical}", "{mode: practical, roll_time_constant_s: 0.5}"))
    flights = compare.fly_all([f], laws, ["duration_s=1"])
    flown = [(law, fl.scenario.controller.roll_time_constant_s) for _, law, fl in flights]
    assert flown == [(law, 0.5) for law in laws], flown
    assert all(fl.status == "completed" for _, _, fl in flights)
    table = compare.markdown(compare.table(flights))
    for label in ("flores, practical mode", "l1_tecs, retuned, mission", "npfg_tecs, retuned, mission"):
        assert f"| circle-r40-calm | {label} | 0.5 s |" in table, table
    plan = compare.plan_flights([SCENARIO_DIR / "circle-r40-calm.yaml"], laws, [])
    assert [compare.roll_loop(sc) for _, _, sc in plan] == ["0.32 s (fwjsb)"] * 3


def test_a_law_whose_block_is_not_a_lawspec_is_refused_at_registration_so_every_law_has_the_loops_keys():
    """compare, sweep and tune carry every loop key (LOOP_KEYS) to every law: a plug-in's block that is a bare Section
    (no guidance_rate_hz, attitude, ...) is refused by register in one line, before any flight can meet it."""
    from typing import Literal

    from fwjsb.control import registry
    from fwjsb.control.law import LOOP_KEYS
    from fwjsb.core.spec import Section

    class LooplessSpec(Section):  # a plug-in's block without the LawSpec keys
        law: Literal["loopless"] = "loopless"

    with pytest.raises(ValueError, match=r"^LooplessSpec must subclass fwjsb.LawSpec with law: Literal\['loopless'\]"):
        registry.register(registry.Law("loopless", LooplessSpec, lambda setup: None, "attitude", plants=("jsbsim",)))
    assert "loopless" not in registry.LAWS
    assert all(key in law.spec.model_fields for law in registry.LAWS.values() for key in LOOP_KEYS)


# --------------------------------------------------------------------------------------------------
# Assembled as the autopilots fly them (fwjsb/control/baselines.py's docstring)
# --------------------------------------------------------------------------------------------------
PATH_FILES = {"circle": "circle-r40-calm", "line": "line-offset-30m", "waypoints": "waypoints",
              "figure_eight": "figure-eight"}


@pytest.mark.parametrize("path", PATH_FILES)
def test_l1_tecs_flies_every_path_type_as_arduplane_a_loiter_or_a_waypoint_mission(path):
    """A circle is a loiter at loiter_radius's radius; every other path a mission whose legs L1 flies one after the
    other (the waypoint index advances; on the closed figure-eight it comes round again): no tangent-line stand-in."""
    from fwjsb.airframe.model import eas2tas
    from fwjsb.control.ardupilot_mission import l1_distance_m, loiter_radius_m
    from fwjsb.control.l1 import MODE_LINE, MODE_LOITER_CAPTURE, MODE_LOITER_CIRCLE, MODE_TO_A, MODE_TO_B
    from fwjsb.control.mission_plan import mission_waypoints

    flight = fly(PATH_FILES[path], "l1_tecs")
    df, m = flight.frame, flight.metrics
    assert m["fault"] is None and m["cross_track_rms_m"] < 1.2, m["cross_track_rms_m"]  # the stand-in: 1.45-1.57 m
    if path == "circle":  # retuned: NAVL1_LIM_BANK at the 45 deg bank limit, which flies 40 m at 100 m
        assert set(df.l1_mode.unique()) <= {MODE_LOITER_CAPTURE, MODE_LOITER_CIRCLE} and df.waypoint_index.isna().all()
        k, v_eas = eas2tas(df.h_m.iloc[-1]), df.airspeed_demand_mps.iloc[-1] / eas2tas(df.h_m.iloc[-1])
        assert df.loiter_radius_m.iloc[-1] == loiter_radius_m(40.0, k, v_eas, 45.0) == 40.0, df.loiter_radius_m.iloc[-1]
        return
    assert set(df.l1_mode.unique()) <= {MODE_LINE, MODE_TO_A, MODE_TO_B} and df.loiter_radius_m.isna().all()
    sc = flight.scenario
    legs = mission_waypoints(flight.path, l1_distance_m(baselines.l1_params(sc), flight.airspeed_ref_mps))
    index = df.waypoint_index.to_numpy()
    if path == "line":
        assert len(legs) == 2 and (index == 1).all()  # one leg, its two ends
        return
    advances = (index[1:] != index[:-1]).sum()
    flown_s = m["path_speed_mps"] * (df.t_s.iloc[-1] - sc.expect.after_s) + sc.expect.after_s * flight.airspeed_ref_mps
    assert advances >= 0.8 * flown_s / (1.5 * l1_distance_m(baselines.l1_params(sc), flight.airspeed_ref_mps))
    if path == "figure_eight":
        assert index.min() == 1 and (index[1:] < index[:-1]).any()  # the mission loops back to its first leg


def test_navl1_lim_bank_is_arduplanes_0_when_published_the_bank_limit_when_retuned_and_sizes_the_loiter():
    """published: NAVL1_LIM_BANK 0, the 40 m circle flown at 40 x EAS2TAS(100 m)^2 = 40.386 m; retuned: limits.bank_deg,
    whatever the scenario's limit, at which a 13 m/s loiter flies the 40 m asked for (sea-level radius 17.2 m at
    45 deg, 29.3 m at 30 deg: both under 40 m); a gain set in the file wins over either."""
    from fwjsb.airframe.model import eas2tas, load_airframe

    f = SCENARIO_DIR / "circle-r40-calm.yaml"
    for sets, lim_bank in ((["controller={law: l1_tecs, tuning: published}"], 0.0),
                           (["controller={law: l1_tecs}"], 45.0),
                           (["controller={law: l1_tecs}", "limits.bank_deg=30"], 30.0),
                           (["controller={law: l1_tecs, gains: {navl1_lim_bank_deg: 20}}"], 20.0)):
        sc = load_scenario(f, sets)
        values = sc.controller.gain_values(sc, load_airframe(str(sc.airframe_xml())), 12.87)
        assert baselines.navl1_lim_bank_deg(sc) == values["navl1_lim_bank_deg"] == lim_bank, (sets, values)
        assert values["wp_radius_m"] == 90.0
    published = fly("circle-r40-calm", "l1_tecs", "controller.tuning=published", "duration_s=2").frame
    retuned = fly("circle-r40-calm", "l1_tecs", "limits.bank_deg=30", "duration_s=2").frame
    k_sq = eas2tas(published.h_m.iloc[-1]) ** 2
    assert published.loiter_radius_m.iloc[-1] == pytest.approx(40.0 * k_sq, rel=1e-5)  # h of the last 10 Hz step
    assert published.loiter_radius_m.iloc[-1] == pytest.approx(40.386, abs=1e-3)
    assert (retuned.loiter_radius_m == 40.0).all(), retuned.loiter_radius_m.describe()


def test_nav_acc_rad_is_declared_at_px4s_10_m_and_tune_may_search_it():
    """NAV_ACC_RAD switches a PX4 mission's legs (tests/test_px4_mission.py flies it): PX4's 10 m in both tunings, a
    gain in the file wins, and fwjsb tune searches 2-50 m (log)."""
    from fwjsb.airframe.model import load_airframe

    for sets, value in ((["controller={law: npfg_tecs}"], 10.0), (["controller={law: npfg_tecs, tuning: published}"],
                                                                  10.0),
                        (["controller={law: npfg_tecs, gains: {nav_acc_rad_m: 30}}"], 30.0)):
        sc = load_scenario(SCENARIO_DIR / "waypoints.yaml", sets)
        values = sc.controller.gain_values(sc, load_airframe(str(sc.airframe_xml())), 12.87)
        assert values["nav_acc_rad_m"] == baselines.nav_acc_rad_m(sc) == value, (sets, values)
    extra = baselines.NpfgTecsGainsSpec.model_fields["nav_acc_rad_m"].json_schema_extra
    assert extra["tune"] == {"low": 2.0, "high": 50.0, "scale": "log"}, extra


@pytest.mark.parametrize("path", ("waypoints", "figure_eight"))
def test_npfg_tecs_flies_the_curved_paths_on_their_geometry_in_offboard_mode(path):
    flight = fly(PATH_FILES[path], "npfg_tecs", "controller.path_mode=offboard")
    m = flight.metrics
    assert m["fault"] is None and m["cross_track_rms_m"] < 0.5, m["cross_track_rms_m"]  # 0.41 / 0.15 m measured
    assert flight.frame.waypoint_index.isna().all()


def test_arduplane_runs_navigation_and_tecs_at_10_hz_and_holds_the_demands_between():
    df = fly("line-offset-30m", "l1_tecs", "duration_s=6").frame
    assert baselines.ARDUPLANE_NAV_PERIOD_S / df.t_s.diff().median() == pytest.approx(4.0)
    for column in ("phi_cmd_rad", "theta_cmd_rad", "throttle_demand", "lateral_accel_cmd_mps2"):
        blocks = df[column].to_numpy().reshape(-1, 4)
        assert (blocks == blocks[:, :1]).all(), column  # constant within each 0.1 s
        assert (blocks[1:, 0] != blocks[:-1, 0]).sum() > 0.5 * len(blocks), column  # and new at each 0.1 s


def test_arduplanes_tecs_reads_the_accelerometers_speed_rate_at_every_guidance_step(monkeypatch):
    """AP_TECS::_update_speed: specific force x - g sin(theta), as l1_tecs hands it to TECS.update_50hz at every
    guidance step (40 Hz), while update_pitch_throttle runs every 4th (10 Hz)."""
    from fwjsb.airframe.model import G0
    from fwjsb.control.tecs import TECS

    seen, slow = [], []
    update_50hz, update = TECS.update_50hz, TECS.update

    def spy_50hz(self, v, accel_x_mps2=None):
        seen.append(accel_x_mps2)
        return update_50hz(self, v, accel_x_mps2)

    def spy(self, *args, **kwargs):
        slow.append(self.speed_dt_s)
        return update(self, *args, **kwargs)

    monkeypatch.setattr(TECS, "update_50hz", spy_50hz)
    monkeypatch.setattr(TECS, "update", spy)
    df = fly("line-offset-30m", "l1_tecs", "duration_s=2").frame
    expected = (df.accel_x_mps2 - G0 * np.sin(df.theta_rad)).to_numpy()
    assert seen == pytest.approx(expected.tolist(), abs=1e-12)
    assert slow == [0.025] * len(expected[::4])


@pytest.mark.parametrize("plant", ("jsbsim", "reduced"))
def test_the_recorded_body_x_specific_force_is_what_an_accelerometer_reads(plant):
    """In steady flight specific force x - g sin(theta) is the rate of change of the forward speed: the mean over a
    settled straight flight matches dV/dt of the recorded airspeed, and the specific force itself is g sin(theta)."""
    from fwjsb.airframe.model import G0

    if plant == "jsbsim":
        df = fly("line-offset-30m", "l1_tecs", "initial.y_m=0", "duration_s=30").frame
    else:
        df = run(load_scenario(SCENARIO_DIR / "paper-sec4-reduced.yaml", ["duration_s=30"])).frame
    late = df[df.t_s > 15.0]
    vdot = np.gradient(late.airspeed_mps.to_numpy(), late.t_s.to_numpy())
    speed_rate = late.accel_x_mps2.to_numpy() - G0 * np.sin(late.theta_rad.to_numpy())
    assert abs(speed_rate.mean() - vdot.mean()) < 0.02
    assert late.accel_x_mps2.mean() == pytest.approx(G0 * np.sin(late.theta_rad).mean(), abs=0.05)


def test_px4_slews_its_roll_setpoint_at_90_deg_per_s():
    """The 30 m approach asks for a full bank at once; the roll setpoint ramps at FW_PN_R_SLEW_MAX."""
    df = fly("line-offset-30m", "npfg_tecs", "duration_s=3").frame
    step = math.radians(baselines.PX4_ROLL_SLEW_DEG_S) * df.t_s.diff().median()
    dphi = df.phi_cmd_rad.diff().abs().iloc[1:]
    assert dphi.max() <= step * (1 + 1e-9) and (dphi > 0.99 * step).sum() >= 10  # the limit binds, then holds
    assert (df.bank_demand_rad.abs() > df.phi_cmd_rad.abs() + 0.1).any()  # NPFG asked for more than the ramp gave


def test_px4_slews_its_airspeed_setpoint_at_1_mps2_up_to_npfgs_minimum_ground_speed_airspeed():
    df = fly("circle-r120-wind-15mps-npfg-tecs", "npfg_tecs").frame
    dv = df.airspeed_setpoint_mps.diff().abs().iloc[1:]
    assert dv.max() <= 1.0 * df.t_s.diff().median() * (1 + 1e-9)
    assert df.airspeed_setpoint_mps.max() == pytest.approx(20.0, abs=0.05)  # 5 m/s over the ground into 15 m/s


def test_npfg_tecs_flies_px4s_tecs_with_px4s_defaults_when_published_and_its_own_keys():
    from fwjsb.control.px4_tecs import PX4TECSParams
    from fwjsb.core.errors import InputError

    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs, tuning: published}"])
    assert baselines.px4_tecs_params(sc, None, 12.9) == PX4TECSParams(throttle_trim=0.6)  # every FW_T_* default
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml",
                       ["controller={law: npfg_tecs, gains: {tecs_alt_time_const_s: 3, tecs_rll2thr: 0}}"])
    from fwjsb.airframe.model import load_airframe

    p = baselines.px4_tecs_params(sc, load_airframe(str(sc.airframe_xml())), 12.87)
    assert (p.alt_time_const_s, p.rll2thr) == (3.0, 0.0)
    with pytest.raises(InputError, match="controller.gains.tecs_thr_damp: unknown key"):  # ArduPilot's name
        load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs, gains: {tecs_thr_damp: 1}}"])
    df = fly("circle-r40-calm", "npfg_tecs", "duration_s=2").frame
    assert {"ste_rate_setpoint_w_per_kg", "seb_rate_estimate_w_per_kg", "underspeed_ratio"} <= set(df.columns)


def test_npfgs_wind_handling_engages_in_the_wind_scenarios():
    """At 0.8 of the airspeed the minimum ground speed raises the airspeed; above the airspeed the bearing becomes
    infeasible where the airplane points into the wind, and the airspeed goes up to make headway. The adaptive period
    stays at the retuned 6 s on both (its bounds, 4.2 s and >= 35 s, do not bind: docs/laws.md)."""
    d = fly("circle-r80-wind-10mps-npfg-tecs", "npfg_tecs").frame.query("t_s >= 60")
    assert d.feasibility.min() == 1.0 and d.airspeed_setpoint_mps.max() > 15.0
    assert (d.npfg_period_s == baselines.RETUNED_NPFG_PERIOD_S).all()
    d = fly("circle-r120-wind-15mps-npfg-tecs", "npfg_tecs").frame.query("t_s >= 60")
    assert d.feasibility.min() < 0.1 and 0.05 < (d.feasibility < 0.999).mean() < 0.5
    assert d.airspeed_mps.max() > 18.0 and d.ground_speed_mps.min() > 3.0
    assert (d.npfg_period_s == baselines.RETUNED_NPFG_PERIOD_S).all()


def test_on_arduplanes_half_second_roll_response_npfgs_period_lower_bound_binds_the_6_s_period():
    """The same 10 m/s wind circle with the bank loop designed for 0.5 s: NPFG_ROLL_TC follows it, the curved-path
    lower bound 4 pi tau zeta x 1.5 = 6.6 s rises above the 6 s period, and the period adapts."""
    from fwjsb.control.npfg import period_lower_bound_s

    tau = baselines.roll_time_constant_s(0.5)
    assert period_lower_bound_s(0.2, 1.0, 1.0, tau, 0.7) * 1.5 == pytest.approx(6.6, abs=0.05)
    d = fly("circle-r80-wind-10mps-npfg-tecs", "npfg_tecs", "controller.roll_time_constant_s=0.5",
            "duration_s=90").frame.query("t_s >= 60")
    assert d.npfg_period_s.max() > 6.3


def test_the_library_verdict_ranks_a_law_that_makes_no_headway_last_and_reads_missing_faults_as_none():
    from tools.compare_library import ranking, verdict

    def row(rms, speed, fault=math.nan):  # pandas 3 holds a missing fault in a text column as NaN
        return {"cross_track_rms_m": rms, "path_speed_mps": speed, "fault": fault, "wind_speed_mps": 15.0,
                "airspeed_ref_mps": 12.87, "altitude_rms_m": 0.1}

    rows = {"flores": row(0.2, 0.05), "l1_tecs": row(0.5, 8.0), "npfg_tecs": row(0.55, 8.0)}
    ranked, winners, stuck = ranking(rows)
    assert ranked == ["l1_tecs", "npfg_tecs", "flores"] and winners == ["l1_tecs", "npfg_tecs"] and stuck == ["flores"]
    text = verdict(rows, "circle", False)
    assert text.startswith("l1_tecs and npfg_tecs tie") and "flores 0.05 m/s along the path: no headway" in text
    assert "faults" not in text
    rows["l1_tecs"]["fault"] = "stall"
    assert "l1_tecs faults (stall)" in verdict(rows, "circle", False)
    rows = {"flores": row(math.nan, math.nan), "l1_tecs": row(0.5, 8.0), "npfg_tecs": row(0.2, 8.0)}  # no figure
    assert ranking(rows)[0] == ["npfg_tecs", "l1_tecs", "flores"] and verdict(rows, "circle", False).startswith(
        "npfg_tecs best")
    # a weave of 10 deg or more is named, whatever the rank; below it, nothing is said
    rows = {"flores": row(0.2, 8.0), "l1_tecs": row(0.5, 8.0), "npfg_tecs": row(0.3, 8.0)}
    for law, weave in (("flores", 2.0), ("l1_tecs", 13.7), ("npfg_tecs", 9.9)):
        rows[law].update(bank_weave_deg=weave, cross_track_weave_m=weave / 40.0)
    text = verdict(rows, "figure_eight", False)
    assert "l1_tecs weaves (13.7 deg of bank, 0.342 m across the track, faster than 4 s)" in text, text
    assert "flores weaves" not in text and "npfg_tecs weaves" not in text


def test_a_guidance_rate_pxs_tecs_cannot_take_is_refused_at_validation_naming_the_key():
    from fwjsb.core.errors import InputError

    with pytest.raises(InputError, match="controller.guidance_rate_hz: npfg_tecs runs PX4's TECS, which takes 1-1000"):
        load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs, guidance_rate_hz: 0.5}"])
    with pytest.raises(InputError, match="rate_hz: npfg_tecs runs PX4's TECS"):
        load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["controller={law: npfg_tecs}", "rate_hz=1500"])


def test_the_throttle_trim_is_clamped_into_the_limits_and_a_trim_outside_them_names_its_gain():
    from fwjsb.airframe.model import load_airframe
    from fwjsb.core.errors import InputError

    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml",
                       ["controller={law: npfg_tecs}", "limits.throttle_max=0.3"])

    assert baselines.px4_tecs_params(sc, load_airframe(str(sc.airframe_xml())), 12.87).throttle_trim == 0.3
    with pytest.raises(InputError, match="controller.gains.tecs_throttle_trim: throttle_trim"):
        load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml",
                      ["controller={law: npfg_tecs, gains: {tecs_throttle_trim: 0.9}}", "limits.throttle_max=0.8"])


def test_the_autopilots_join_an_open_path_at_its_closest_point_and_a_start_past_its_end_is_refused():
    """initial.s0_m is the paper's law's particle start; a loiter, a mission and NPFG join at the closest point, so a
    start whose closest point is the end of an open path would end at once whatever s0_m says."""
    from fwjsb.core.errors import InputError
    from fwjsb.scenario.feasibility import skipped_legs

    beyond = ["initial.x_m=605", "initial.y_m=950", "initial.s0_m=0"]
    load_scenario(SCENARIO_DIR / "waypoints.yaml", beyond)  # the paper's law flies it from s0 = 0
    for law in LAWS:
        with pytest.raises(InputError, match=f"initial: {law} joins the path at its closest point"):
            load_scenario(SCENARIO_DIR / "waypoints.yaml", [f"controller={{law: {law}}}", *beyond])
        sc = load_scenario(SCENARIO_DIR / "waypoints.yaml", [f"controller={{law: {law}}}", "initial.x_m=605",
                                                              "initial.y_m=500", "initial.s0_m=0"])
        assert "joins the path at its closest point" in skipped_legs(sc) and "legs 1-3 are never flown" in \
            skipped_legs(sc)


@pytest.mark.parametrize("law", LAWS)
def test_a_reference_airspeed_below_the_minimum_builds_the_airframe_figures_at_the_minimum(law):
    """A fuzzed references.airspeed_mps of 5e-324 divided by zero in the figures' bisection (a traceback at
    validation): the autopilots fly a reference below AIRSPEED_MIN at it, and their figures are taken there."""
    sc = load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", [f"controller={{law: {law}}}",
                                                               "references.airspeed_mps=5e-324"])
    assert sc.controller.law == law
