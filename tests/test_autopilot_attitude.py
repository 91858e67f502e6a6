"""The autopilots' own attitude controllers (controller.attitude: ardupilot, px4): each function against hand-computed
values, a 20 deg bank step on the 6-DOF airplane per family, and the scenario key's rules (every law on the same
controllers, Python only, the default unchanged)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import get_args

import numpy as np
import pytest

from fwjsb.core.errors import InputError
from fwjsb.core.states import Command
from fwjsb.inner import ardupilot_attitude as ap
from fwjsb.inner import px4_attitude as px4
from fwjsb.inner.attitude import FAMILIES, FWJSB, roll_time_constant_s
from fwjsb.scenario.loader import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "fwjsb" / "scenarios"
G = 9.80665
DT = 0.01
DEG = math.radians(1.0)


# --- ArduPilot -----------------------------------------------------------------------------------------------------
def test_ardupilot_speed_scaler_is_scaling_speed_over_eas_within_its_bounds():
    prm = ap.ArduPilotAttitudeParams()  # SCALING_SPEED 15, AIRSPEED_MIN 9, AIRSPEED_MAX 22
    assert ap.speed_scaler(13.0, prm) == pytest.approx(15.0 / 13.0, rel=1e-12)
    assert ap.speed_scaler(3.0, prm) == pytest.approx(15.0 / (0.7 * 9.0), rel=1e-12)  # max(2, 2.381)
    assert ap.speed_scaler(60.0, prm) == pytest.approx(15.0 / 44.0, rel=1e-12)  # min(0.5, 0.341)


def test_ardupilot_turn_pitch_rate_offset_is_the_level_turns_body_pitch_rate():
    prm = ap.ArduPilotAttitudeParams()
    phi, theta = math.radians(30.0), math.radians(5.0)
    want = math.cos(theta) * G / (13.0 * 1.02) * math.tan(phi) * math.sin(phi)  # 0.2125 rad/s
    assert ap.coordination_rate_offset_rad_s(phi, theta, 13.0, 1.02, prm) == pytest.approx(want, rel=1e-12)
    assert ap.coordination_rate_offset_rad_s(-phi, theta, 13.0, 1.02, prm) == pytest.approx(want, rel=1e-12)
    # below AIRSPEED_MIN the speed is AIRSPEED_MIN; beyond 80 deg the bank is 80 deg; beyond 70 deg of pitch none
    slow = math.cos(theta) * G / 9.0 * math.tan(phi) * math.sin(phi)
    assert ap.coordination_rate_offset_rad_s(phi, theta, 5.0, 1.0, prm) == pytest.approx(slow, rel=1e-12)
    steep = G / 13.0 * math.tan(math.radians(80.0)) * math.sin(math.radians(80.0))
    assert ap.coordination_rate_offset_rad_s(math.radians(85.0), 0.0, 13.0, 1.0, prm) == pytest.approx(steep)
    assert ap.coordination_rate_offset_rad_s(phi, math.radians(75.0), 13.0, 1.0, prm) == 0.0


def test_ac_pid_takes_the_first_target_as_it_is_then_low_passes_it_at_fltt():
    g = ap.ROLL_RATE_DEFAULTS  # P 0.08, I 0.15, FF 0.345, FLTT 3 Hz, FLTE off
    pid = ap.AcPid(g, DT)
    assert pid.update_all(1.0, 0.4, limit=False) == pytest.approx(0.08 * 0.6 + 0.15 * 0.6 * DT, rel=1e-12)
    assert pid.feed_forward() == pytest.approx(0.345, rel=1e-12)
    alpha = DT / (DT + 1.0 / (2.0 * math.pi * 3.0))  # 0.1586
    target = 1.0 + alpha * (2.0 - 1.0)
    i = 0.15 * 0.6 * DT + 0.15 * (target - 0.4) * DT
    assert pid.update_all(2.0, 0.4, limit=False) == pytest.approx(0.08 * (target - 0.4) + i, rel=1e-12)
    assert pid.feed_forward() == pytest.approx(0.345 * target, rel=1e-12)


def test_ac_pid_integrator_only_unwinds_while_the_output_is_limited():
    pid = ap.AcPid(ap.ROLL_RATE_DEFAULTS, DT)
    pid.update_all(1.0, 0.0, limit=False)
    held = pid.integrator
    assert held > 0.0
    pid.update_all(1.0, 0.0, limit=True)  # the error would grow it: held
    assert pid.integrator == held
    pid.update_all(1.0, 2.0, limit=True)  # the error (-1) shrinks it: allowed
    assert pid.integrator == pytest.approx(held - 0.15 * 1.0 * DT, rel=1e-12)


def test_ardupilot_first_step_of_a_bank_demand_is_ff_plus_p_plus_i_in_45_deg_of_throw():
    prm = ap.ArduPilotAttitudeParams()  # the published defaults
    ctl = ap.ArduPilotAttitude(prm, DT)
    s = 15.0 / 13.0
    aileron, elevator = ctl.update(20 * DEG, 0.0, 0.0, 0.0, 0.0, 0.0, 13.0, 1.0)
    rate = 20 * DEG / 0.5  # RLL2SRV_TCONST
    out = 0.345 * rate * s + 0.08 * rate * s * s + 0.15 * rate * s * s * DT  # FF / (s EAS2TAS) of the scaled target
    assert aileron == pytest.approx(out / math.radians(45.0), rel=1e-12)  # 0.650
    assert elevator == 0.0  # level, no pitch error: no pitch demand
    # a pitch error and a bank: the pitch rate is the error / PTCH2SRV_TCONST plus the turn's offset; nose up is a
    # negative fwjsb elevator
    ctl = ap.ArduPilotAttitude(prm, DT)
    _, elevator = ctl.update(0.0, 2 * DEG, 10 * DEG, 0.0, 0.0, 0.0, 13.0, 1.0)
    q = 2 * DEG / 0.5 + G / 13.0 * math.tan(10 * DEG) * math.sin(10 * DEG)
    want = 0.345 * q * s + 0.04 * q * s * s + 0.15 * q * s * s * DT
    assert elevator == pytest.approx(-want / math.radians(45.0), rel=1e-12)


def test_ardupilot_output_is_limited_to_full_throw():
    ctl = ap.ArduPilotAttitude(ap.ArduPilotAttitudeParams(), DT)
    aileron, _ = ctl.update(45 * DEG, 0.0, -45 * DEG, 0.0, 0.0, 0.0, 13.0, 1.0)
    assert aileron == 1.0


# --- PX4 -----------------------------------------------------------------------------------------------------------
def test_px4_airspeed_scaling_is_trim_over_the_constrained_airspeed():
    prm = px4.Px4AttitudeParams()  # FW_AIRSPD_TRIM 15, STALL 7, MAX 20
    assert px4.airspeed_scaling(13.0, prm) == pytest.approx(15.0 / 13.0, rel=1e-12)
    assert px4.airspeed_scaling(4.0, prm) == pytest.approx(15.0 / 7.0, rel=1e-12)
    assert px4.airspeed_scaling(30.0, prm) == pytest.approx(15.0 / 20.0, rel=1e-12)


def test_px4_turn_rate_uses_the_bank_within_the_setpoints_size():
    prm = px4.Px4AttitudeParams()
    theta = 5 * DEG
    assert px4.turn_yaw_rate_rad_s(20 * DEG, 30 * DEG, theta, 13.0, prm) == pytest.approx(
        math.tan(20 * DEG) * math.cos(theta) * G / 13.0, rel=1e-12)
    assert px4.turn_yaw_rate_rad_s(40 * DEG, 30 * DEG, theta, 13.0, prm) == pytest.approx(
        math.tan(30 * DEG) * math.cos(theta) * G / 13.0, rel=1e-12)


def test_px4_body_rate_setpoints_are_angle_errors_over_tc_with_the_turn_compensation():
    prm = px4.Px4AttitudeParams()  # FW_R_TC = FW_P_TC = 0.4 s
    phi, theta, r = 20 * DEG, 4 * DEG, 0.3
    p_sp, q_sp, pitch_euler = px4.body_rate_setpoints(25 * DEG, 6 * DEG, phi, theta, r, prm)
    assert p_sp == pytest.approx(5 * DEG / 0.4 - math.sin(theta) * r, rel=1e-12)
    assert pitch_euler == pytest.approx(2 * DEG / 0.4, rel=1e-12)
    assert q_sp == pytest.approx(math.cos(phi) * 2 * DEG / 0.4 + math.cos(theta) * math.sin(phi) * r, rel=1e-12)
    p_sp, q_sp, _ = px4.body_rate_setpoints(90 * DEG, -60 * DEG, 0.0, 0.0, 0.0, prm)
    assert (p_sp, q_sp) == (pytest.approx(70 * DEG), pytest.approx(-60 * DEG))  # FW_R_RMAX, FW_P_RMAX_NEG


def test_px4_rate_axis_scales_p_and_i_by_s_squared_and_the_feed_forward_by_s():
    g = px4.ROLL_RATE_DEFAULTS  # P 0.05, I 0.1, FF 0.5, IMAX 0.2
    axis = px4.Px4RateAxis(g, DT)
    s = 1.2
    assert axis.update(0.5, 0.1, s) == pytest.approx((0.05 * 0.4 + 0.5 / s * 0.5) * s * s, rel=1e-12)
    fade = 1.0 - (0.4 / math.radians(400.0)) ** 2
    assert axis.integral == pytest.approx(fade * 0.1 * 0.4 * DT, rel=1e-12)
    i = axis.integral
    assert axis.update(0.5, 0.1, s) == pytest.approx((0.05 * 0.4 + i + 0.5 / s * 0.5) * s * s, rel=1e-12)


def test_px4_rate_axis_does_not_integrate_further_into_a_saturated_output():
    axis = px4.Px4RateAxis(px4.ROLL_RATE_DEFAULTS, DT)
    assert axis.update(5.0, 0.0, 1.0) == 1.0  # 2.75 before the limit
    held = axis.integral
    axis.update(5.0, 0.0, 1.0)
    assert axis.integral == held


# --- the gains for uav3kg ------------------------------------------------------------------------------------------
def _reference():
    from fwjsb.airframe.model import RHO_SL, load_airframe

    af = load_airframe("uav3kg")
    cl = float(af.cl_static(af.best_lift_to_drag_alpha_rad()))
    return af, 0.5 * RHO_SL * af.level_flight_airspeed_mps(cl) ** 2


def test_the_feed_forwards_fly_the_steady_rate_the_airframe_gives_for_that_surface():
    """The FF choice: at the reference airspeed the feed-forward alone commands the aileron whose steady roll rate is
    the demanded rate (L_a a / |L_p| = p), as AUTOTUNE finds it; everything else at the published defaults."""
    from fwjsb.inner.design import design, steady_rate_surfaces

    af, qbar = _reference()
    v = math.sqrt(2.0 * qbar / 1.225)
    roll = design(af, qbar).roll
    need = steady_rate_surfaces(af, qbar)
    assert need.aileron_per_rad_s == pytest.approx(roll.rate_damping / roll.control_power, rel=1e-9)
    a = ap.ardupilot_params(af, qbar, 45 * DEG)
    assert a.roll_rate.ff * (15.0 / v) / math.radians(45.0) == pytest.approx(need.aileron_per_rad_s, rel=1e-9)
    assert a.pitch_rate.ff * (15.0 / v) / math.radians(45.0) == pytest.approx(need.elevator_per_rad_s, rel=1e-9)
    assert (a.roll_rate.p, a.roll_rate.i, a.pitch_rate.p, a.roll_tconst_s) == (0.08, 0.15, 0.04, 0.5)
    p = px4.px4_params(af, qbar)
    assert p.roll_rate.ff * 15.0 / v == pytest.approx(need.aileron_per_rad_s, rel=1e-9)
    assert (p.roll_rate.p, p.roll_rate.i, p.roll_rate.imax, p.roll_tc_s) == (0.05, 0.1, 0.2, 0.4)


# --- flown: a bank step per family ---------------------------------------------------------------------------------
def _bank_step(attitude: str, seconds: float = 6.0):
    from fwjsb.plants.jsbsim.plant import InitialState, InnerLoopSettings, JSBSimPlant

    plant = JSBSimPlant("uav3kg", 120.0, InnerLoopSettings(where="python", throttle_direct=True, attitude=attitude))
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    plant.apply(Command.attitude(trim.throttle, plant.observe().theta_rad, 20 * DEG))
    t, phi = [], []
    for _ in range(int(seconds * 120)):
        plant.step()
        st = plant.observe()
        t.append(st.t_s)
        phi.append(math.degrees(st.phi_rad))
    plant.release()
    return np.array(t), np.array(phi)


@pytest.mark.parametrize(("attitude", "tc_s"), [("ardupilot", 0.5), ("px4", 0.4)])
def test_a_20_deg_bank_step_at_13_mps_rises_with_the_autopilots_time_constant(attitude, tc_s):
    """Measured (6-DOF uav3kg, trimmed at 13 m/s, pitch held): ardupilot t63 0.458 s, peak 21.97 deg; px4 0.417 s,
    21.04 deg. The published feed-forwards were slower: 0.583 s and 0.500 s (docs/laws.md)."""
    t, phi = _bank_step(attitude)
    t63 = t[np.argmax(phi >= 0.632 * 20.0)]
    assert abs(t63 - tc_s) < 0.08, f"{attitude}: 63 % of the step at {t63:.3f} s, time constant {tc_s} s"
    assert phi.max() < 20.0 + 3.0, f"{attitude}: overshoot to {phi.max():.2f} deg"
    tail = phi[t > t[-1] - 1.5]
    assert tail.max() - tail.min() < 0.5, f"{attitude}: {tail.max() - tail.min():.3f} deg peak to peak at the end"
    assert abs(phi[-1] - 20.0) < 1.5, f"{attitude}: {phi[-1]:.2f} deg after {t[-1]:.0f} s"


# --- the scenario key ----------------------------------------------------------------------------------------------
def test_the_attitude_names_agree_across_the_key_the_cli_and_the_families():
    from fwjsb.cli.compare import ATTITUDE_FAMILIES
    from fwjsb.control.law import LOOP_KEYS, LawSpec

    literal = next(a for a in get_args(LawSpec.model_fields["attitude"].annotation) if a is not type(None))
    assert get_args(literal) == ATTITUDE_FAMILIES == (FWJSB, *FAMILIES)
    assert "attitude" in LOOP_KEYS


def test_autopilot_attitude_runs_the_inner_loops_in_python_and_refuses_jsbsim_tau_and_the_point_mass():
    path = SCENARIOS / "circle-r40-calm.yaml"
    assert load_scenario(path, ["controller.attitude=px4"]).inner_loops == "python"
    assert load_scenario(path, ["controller.attitude=fwjsb"]).inner_loops == "jsbsim"
    with pytest.raises(InputError, match="controller.inner_loops: the ardupilot attitude controllers run in Python"):
        load_scenario(path, ["controller.attitude=ardupilot", "controller.inner_loops=jsbsim"])
    with pytest.raises(InputError, match="controller.attitude: px4's pitch controller tracks a pitch"):
        load_scenario(path, ["controller.attitude=px4", "controller.elevator=tau"])
    with pytest.raises(InputError, match="controller.attitude: the reduced plant has no attitude loops"):
        load_scenario(path, ["controller.attitude=px4", "plant=reduced"])
    with pytest.raises(InputError, match="controller.attitude"):
        load_scenario(path, ["controller.attitude=inav"])


def test_roll_time_constants_and_the_compare_labels_name_the_attitude_controllers():
    from fwjsb.studies.compare import roll_loop

    path = SCENARIOS / "circle-r40-calm.yaml"
    assert roll_loop(load_scenario(path)) == "0.32 s (fwjsb)"
    assert roll_loop(load_scenario(path, ["controller.attitude=fwjsb"])) == "0.32 s (fwjsb)"
    assert roll_loop(load_scenario(path, ["controller.attitude=ardupilot"])) == "ardupilot 0.5 s"
    assert roll_loop(load_scenario(path, ["controller.attitude=px4"])) == "px4 0.4 s"
    assert roll_loop(load_scenario(path, ["controller.attitude=px4", "controller.roll_time_constant_s=0.6"])) == (
        "px4 0.6 s")
    assert roll_time_constant_s(None, None) == pytest.approx(2 * 1.26 / 7.98)


def test_compare_flies_every_law_on_the_attitude_controllers_set_once(tmp_path):
    import yaml

    from fwjsb.cli.main import build_parser
    from fwjsb.studies.compare import plan_flights

    args = build_parser().parse_args(["compare", "x.yaml", "--attitude", "px4"])
    assert args.attitude == "px4"
    plan = plan_flights([SCENARIOS / "circle-r40-calm.yaml"], ["flores", "l1_tecs", "npfg_tecs"],
                        ["controller.attitude=ardupilot"])
    assert [(law, sc.controller.attitude, sc.inner_loops) for _, law, sc in plan] == [
        ("flores", "ardupilot", "python"), ("l1_tecs", "ardupilot", "python"), ("npfg_tecs", "ardupilot", "python")]
    # from the file's own block too: the file names flores, the other laws fly its attitude controllers
    doc = yaml.safe_load((SCENARIOS / "circle-r40-calm.yaml").read_text())
    doc["controller"] = {**(doc.get("controller") or {}), "attitude": "px4"}
    own = tmp_path / "circle-r40-calm.yaml"
    own.write_text(yaml.safe_dump(doc))
    plan = plan_flights([own], ["l1_tecs", "npfg_tecs"], [])
    assert [(law, sc.controller.attitude) for _, law, sc in plan] == [("l1_tecs", "px4"), ("npfg_tecs", "px4")]


@pytest.mark.parametrize("law", ["flores", "l1_tecs", "npfg_tecs"])
def test_every_laws_bank_and_pitch_go_through_the_chosen_controllers_and_fwjsb_is_the_default(law):
    from fwjsb.flight.loop import run
    from fwjsb.studies.compare import scenario_for

    path = SCENARIOS / "circle-r40-calm.yaml"
    short = ["duration_s=4"]
    default = run(scenario_for(path, law, short)[0]).frame
    named = run(scenario_for(path, law, [*short, "controller.attitude=fwjsb"])[0]).frame
    assert default.equals(named)  # attitude: fwjsb is the default, bit for bit
    for family in FAMILIES:
        other = run(scenario_for(path, law, [*short, f"controller.attitude={family}"])[0]).frame
        for column in ("aileron", "elevator"):
            assert not np.array_equal(other[column].to_numpy(), default[column].to_numpy()), (law, family, column)
        # the 45 deg bank limit bounds the setpoint, not the response: ArduPlane's slower loop overshoots it by ~3 deg
        bank = math.degrees(other["phi_rad"].abs().max())
        assert bank < 45.0 + 5.0, f"{law} on {family}: {bank:.1f} deg of bank"


def test_an_unknown_attitude_family_is_refused_by_the_plant_in_one_line():
    from fwjsb.plants.jsbsim.plant import InnerLoopSettings, JSBSimPlant

    with pytest.raises(InputError, match="controller.attitude: must be fwjsb, ardupilot, px4 or null, got 'inav'"):
        JSBSimPlant("uav3kg", 120.0, InnerLoopSettings(attitude="inav"))


def test_run_says_which_attitude_controllers_flew_and_says_nothing_for_fwjsbs_own(tmp_path):
    import subprocess
    import sys

    from fwjsb.core.resources import SCENARIO_DIR

    def first_line(*sets):
        r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", str(SCENARIO_DIR / "circle-r40-calm.yaml"),
                            "--set", "duration_s=1", *[a for s in sets for a in ("--set", s)], "--out",
                            str(tmp_path / f"run{len(sets)}"), "--no-rrd"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout.splitlines()[0]

    assert first_line() == "circle-r40-calm (jsbsim, flores, practical mode): completed"
    assert first_line("controller.attitude=ardupilot") == (
        "circle-r40-calm (jsbsim, flores, practical mode, ardupilot attitude controllers): completed")
