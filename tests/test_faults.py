"""Faults in flight: each injected, detected, named; the flight ends and what was flown is kept (exit 3)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fwjsb.control.flores as flores
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

FAULTS = sorted((Path(__file__).parent / "fault_scenarios").glob("*.yaml"))
GROUND = Path(__file__).parent / "fault_scenarios" / "ground.yaml"


@pytest.mark.parametrize("path", FAULTS, ids=lambda p: p.stem)
def test_injected_fault_is_detected_and_named(path):
    sc = load_scenario(path)
    flight = run(sc)
    assert flight.status == "fault"
    assert flight.fault.name == sc.expect.fault, f"{flight.fault.name}: {flight.fault.detail}"
    assert "\n" not in flight.fault.detail
    if sc.expect.fault != "trim_failure":
        assert len(flight.frame) > 0 and flight.frame.t_s.iloc[-1] <= flight.fault.t_s + 1e-9


def test_a_command_forced_to_nan_is_a_non_finite_fault(monkeypatch):
    real = flores.longitudinal_law

    def poisoned(*args, **kwargs):
        out = real(*args, **kwargs)
        return out._replace(thrust_n=math.nan)

    monkeypatch.setattr(flores, "longitudinal_law", poisoned)
    sc = load_scenario(GROUND, ["expect.fault=non_finite", "duration_s=2"])
    flight = run(sc)
    assert flight.fault is not None and flight.fault.name == "non_finite"
    assert flight.fault.t_s == 0.0


@pytest.mark.parametrize("inner_loops", ["python", "jsbsim"])
def test_jsbsim_refusing_to_run_is_a_named_fault(monkeypatch, inner_loops):
    from fwjsb.plants.jsbsim.plant import JSBSimPlant

    real_reset = JSBSimPlant.reset

    def reset_then_fail_at_the_100th_run(self, initial):
        trim = real_reset(self, initial)
        real_run, calls = self._run, {"n": 0}

        def run():  # JSBSim's fdm.run(), as the loop calls it
            calls["n"] += 1
            return real_run() and calls["n"] < 100

        self._run = run
        return trim

    monkeypatch.setattr(JSBSimPlant, "reset", reset_then_fail_at_the_100th_run)
    flight = run(load_scenario(GROUND, ["duration_s=2", f"controller.inner_loops={inner_loops}"]))
    assert flight.fault.name == "jsbsim_run_failed"
    assert len(flight.frame) == 100 // 3 + 1  # rows at 40 Hz; the 100th 120 Hz step failed in row 34


def test_cli_exits_3_on_a_fault_and_writes_metrics_with_the_fault(tmp_path):
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", str(FAULTS[0]), "--out", str(tmp_path / "r"),
                        "--no-rrd"], capture_output=True, text=True)
    assert r.returncode == 3, r.stdout + r.stderr
    m = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert m["status"] == "fault" and m["fault"] == load_scenario(FAULTS[0]).expect.fault


def _monitor():
    from fwjsb.evaluation.faults import FaultMonitor
    from fwjsb.scenario.schema import FaultSpec

    return FaultMonitor(FaultSpec(), math.radians(15.0), 0.025)


STATE = dict(t_s=1.0, v_mps=13.0, gamma_rad=0.0, theta_rad=0.1, q_rad_s=0.0, alpha_rad=0.1, x_m=0.0, y_m=0.0,
             h_m=100.0, psi_rad=0.0, course_rad=0.0, ground_speed_mps=13.0)


@pytest.mark.parametrize("field", [*STATE, "phi_rad", "beta_rad", "p_rad_s", "r_rad_s", "thrust_n"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_any_non_finite_state_value_is_named(field, bad):
    from fwjsb.core.errors import FlightFault
    from fwjsb.core.states import ReducedState

    st = ReducedState(**{**STATE, field: bad})
    with pytest.raises(FlightFault) as e:
        _monitor().check(st, (1.0, 0.1, 0.0, 0.0), 0.0, False)
    assert e.value.name == "non_finite"


def test_huge_finite_values_that_overflow_the_sum_are_not_a_non_finite_fault():
    from fwjsb.core.states import ReducedState

    st = ReducedState(**{**STATE, "x_m": 1e308, "y_m": 1e308})  # the sum overflows; every value is finite
    _monitor().check(st, (1.0, 0.1, 0.0, 0.0), 0.0, False)


# --- ground contact: every point of the hull, not JSBSim contacts (issue 27) --------------------------------------
def test_a_banked_airplane_low_over_the_ground_strikes_its_wing_tip_first():
    """Flown at 1.2 m in a 40 deg bank, the lower wing tip (0.64 m below the CG) touches while the gear (0.15 m) is
    still ~1 m up: the fault names the tip, and is found within one guidance step of the tip reaching the ground."""
    import fwjsb

    sc = fwjsb.load("circle-r40-calm", ["duration_s=10", "initial.altitude_m=1.2", "expect.after_s=0",
                                        "faults.max_cross_track_m=1000"])
    loop = fwjsb.FlightLoop(sc, commands="attitude")
    loop.reset()
    while not loop.done:
        loop.step(fwjsb.Command.attitude(0.3, -0.03, math.radians(40.0)))
    flight = loop.finish()
    assert flight.fault is not None and flight.fault.name == "ground_contact", flight.fault
    assert "(right wing tip)" in flight.fault.detail, flight.fault.detail
    def tip_depth(row):  # the right wing tip, (-0.05, 1.0, 0) m from the CG in body axes, below the CG
        return 0.05 * math.sin(row.theta_rad) + math.sin(row.phi_rad) * math.cos(row.theta_rad)

    last, before = flight.frame.iloc[-1], flight.frame.iloc[-2]
    assert last.h_m <= tip_depth(last) and last.h_m > 0.5  # the tip at the ground, the CG and the gear well above
    assert before.h_m > tip_depth(before)  # one guidance step earlier it was still above


def test_the_hull_is_the_xmls_gear_wing_tips_and_tail_from_the_cg_in_body_axes():
    from fwjsb.airframe.model import load_airframe

    hull = {p.name: (round(p.x_m, 9), round(p.y_m, 9), round(p.z_m, 9)) for p in load_airframe("uav3kg").hull}
    assert hull == {"nose": (0.25, 0.0, 0.15), "left main": (-0.06, -0.15, 0.15), "right main": (-0.06, 0.15, 0.15),
                    "left wing tip": (-0.05, -1.0, 0.0), "right wing tip": (-0.05, 1.0, 0.0), "tail": (-0.9, 0.0, 0.05)}


# --- a law's post-flight columns (Controller.flight_columns): bad ones are a named fault, the flight kept ----------
@pytest.mark.parametrize(("columns", "detail"), [
    (lambda n: {"extra": np.zeros(3)}, "has shape (3,)"),
    (lambda n: {"x_m": np.zeros(n)}, "a column the flight records"),
    (lambda n: {"cross_track_m": np.zeros(n)}, "a column the flight records"),
], ids=["wrong length", "a recorded column", "a track column"])
def test_bad_post_flight_columns_are_a_fault_and_the_flight_is_kept(monkeypatch, columns, detail):
    monkeypatch.setattr(flores.FloresController, "flight_columns", lambda self, frame: columns(len(frame)))
    flight = run(load_scenario(GROUND, ["duration_s=2"]))
    assert flight.fault is not None and flight.fault.name == "internal_error" and detail in flight.fault.detail
    assert len(flight.frame) == 80 and not flight.frame["x_m"].eq(0).all()


def test_post_flight_columns_go_in_by_position_named_or_not(monkeypatch):
    """A Series' index is not the rows: named (rows reserved) and unnamed columns alike take its values in order."""
    import pandas as pd

    monkeypatch.setattr(flores.FloresController, "flight_column_names", ("named_v",))
    monkeypatch.setattr(flores.FloresController, "flight_columns",
                        lambda self, frame: {"named_v": pd.Series(np.arange(len(frame)))[::-1],
                                             "unnamed_v": pd.Series(np.arange(len(frame)))[::-1]})
    frame = run(load_scenario(GROUND, ["duration_s=2"])).frame
    assert frame["named_v"].tolist() == frame["unnamed_v"].tolist() == list(range(len(frame) - 1, -1, -1))
