"""The inner loops inside JSBSim (the aircraft XML's "fwjsb inner loops" system) against the Python reference.

They are the same loops with the same gains (JSBSim's copy is loaded from the Python objects), but they do not
give bit-identical series: inside fdm.run() JSBSim's components see the state after this step's propagation,
while the Python loops, called between runs, see it one step (8.3 ms at 120 Hz) older. A maneuvering flight
bounds the difference that latency makes; the tracking metrics of whole scenarios agree within a few per cent.
"""

import math

import numpy as np
import pytest

from fwjsb.adapter import PSF_TO_PA
from fwjsb.inner.bank_from_yaw_rate import yaw_rate_from_bank
from fwjsb.plants.jsbsim_plant import InitialState, InnerLoopSettings, JSBSimPlant
from fwjsb.resources import SCENARIO_DIR
from fwjsb.scenario import load_scenario
from fwjsb.sim import run
from fwjsb.states import Command


def _maneuver(where: str) -> np.ndarray:
    plant = JSBSimPlant(inner=InnerLoopSettings(where=where))
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    rows = []
    for k in range(10 * 120):
        if k % 3 == 0:  # guidance at 40 Hz: bank right, then left; a thrust step; a pitch step
            t = k / 120
            omega = yaw_rate_from_bank(math.radians(30 if t < 4 else -20), 13.0)
            plant.apply(Command(trim.thrust_n + (1.0 if t > 3 else 0.0), trim.theta_rad + (0.05 if t > 6 else 0.0),
                                0.0, omega))
        assert plant.step()
        s = plant.observe()
        rows.append((s.phi_rad, s.theta_rad, s.v_mps, s.beta_rad, s.h_m))
    return np.array(rows)


def test_inner_loops_in_jsbsim_fly_like_the_python_reference():
    py, fcs = _maneuver("python"), _maneuver("jsbsim")
    diff = np.abs(py - fcs).max(axis=0)
    bounds = {"phi (deg)": (math.degrees(diff[0]), 0.6), "theta (deg)": (math.degrees(diff[1]), 0.2),
              "airspeed (m/s)": (diff[2], 0.02), "beta (deg)": (math.degrees(diff[3]), 0.15),
              "altitude (m)": (diff[4], 0.05)}
    over = {k: v for k, v in bounds.items() if v[0] > v[1]}
    assert not over, f"python vs jsbsim inner loops, max difference (bound): {over}"
    assert np.abs(py[:, 0]).max() > math.radians(25), "the maneuver must actually bank"


def test_jsbsim_copy_of_the_gains_comes_from_the_python_loops():
    plant = JSBSimPlant(inner=InnerLoopSettings(where="jsbsim"))
    n = plant.nodes
    assert n.ap_aileron_k_phi.get_double_value() == plant._aileron.k_phi
    assert n.ap_rudder_k_beta.get_double_value() == plant._rudder.k_beta
    assert n.ap_elevator_k_q.get_double_value() == plant._pitch.k_q
    assert n.ap_throttle_k_i.get_double_value() == plant._throttle.integral.gain
    assert n.ap_qbar_ref.get_double_value() * PSF_TO_PA == pytest.approx(plant._pitch.qbar_ref, rel=1e-12)
    python_plant = JSBSimPlant()
    python_plant.reset(InitialState(airspeed_mps=13.0))
    assert python_plant.nodes.ap_enabled.get_double_value() == 0.0, "off unless asked for"


# the four where the two differ most (up to 3.7 %, waypoints airspeed RMS); all ten agree within 4 %
@pytest.mark.parametrize("name", ["paper-circle", "circle-r40-wind-3mps-turbulence-seed1", "waypoints",
                                  "figure-eight"])
def test_scenario_metrics_agree_between_python_and_jsbsim_inner_loops(name):
    path = SCENARIO_DIR / f"{name}.yaml"
    a = run(load_scenario(path, ["controller.inner_loops=python"])).metrics
    b = run(load_scenario(path, ["controller.inner_loops=jsbsim"])).metrics
    for key in ("cross_track_rms_m", "cross_track_max_m", "airspeed_rms_mps", "gamma_rms_rad"):
        assert b[key] == pytest.approx(a[key], rel=0.05), f"{key}: python {a[key]:.4g}, jsbsim {b[key]:.4g}"
    assert a["fault"] is None and b["fault"] is None


def test_the_inner_loops_run_in_jsbsim_by_default_and_in_python_for_the_tau_elevator():
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml").inner_loops == "jsbsim"
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml", ["controller.elevator=tau"]).inner_loops == "python"
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml", ["controller.inner_loops=python"]).inner_loops == "python"


def test_jsbsim_inner_loops_refuse_the_tau_elevator():
    from fwjsb.errors import InputError

    with pytest.raises(InputError, match="controller.inner_loops"):
        JSBSimPlant(inner=InnerLoopSettings(where="jsbsim", elevator_mode="tau"))


def test_a_jsbsim_inner_loop_plant_can_be_reset_and_trimmed_again():
    plant = JSBSimPlant(inner=InnerLoopSettings(where="jsbsim"))
    for v in (13.0, 16.0, 11.0):
        trim = plant.reset(InitialState(airspeed_mps=v))
        assert abs(trim.airspeed_mps - v) < 0.01
        plant.apply(Command(trim.thrust_n, trim.theta_rad, 0.0, 0.0))
        for _ in range(120):
            assert plant.step()
