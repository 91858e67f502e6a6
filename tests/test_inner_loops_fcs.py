"""The inner loops inside JSBSim (the aircraft XML's "fwjsb inner loops" system) against the Python reference.

They are the same loops with the same gains (JSBSim's copy is loaded from the Python objects), the same inputs
(inside fdm.run() JSBSim propagates first, so its components read the attitude and rates sampled at the end of
the last run, as the Python loops called between runs do; the throttle position is set with the command) and
the same floating-point operations in the same order. So the two give the same series, bit for bit.
"""

import math

import numpy as np
import pytest

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.core.states import Command
from fwjsb.flight.loop import run
from fwjsb.inner.bank_from_yaw_rate import yaw_rate_from_bank
from fwjsb.plants.jsbsim.plant import InitialState, InnerLoopSettings, JSBSimPlant
from fwjsb.scenario.loader import load_scenario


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


def test_inner_loops_in_jsbsim_fly_exactly_like_the_python_reference():
    py, fcs = _maneuver("python"), _maneuver("jsbsim")
    np.testing.assert_array_equal(fcs, py)
    assert np.abs(py[:, 0]).max() > math.radians(25), "the maneuver must actually bank"


def test_jsbsim_copy_of_the_gains_comes_from_the_python_loops():
    plant = JSBSimPlant(inner=InnerLoopSettings(where="jsbsim"))
    n = plant.nodes
    assert n.ap_aileron_k_phi.get_double_value() == plant._aileron.k_phi
    assert n.ap_rudder_k_beta.get_double_value() == plant._rudder.k_beta
    assert n.ap_elevator_k_q.get_double_value() == plant._pitch.k_q
    assert n.ap_throttle_k_i.get_double_value() == plant._throttle.integral.gain
    assert n.ap_qbar_ref.get_double_value() == plant._pitch.qbar_ref
    python_plant = JSBSimPlant()
    python_plant.reset(InitialState(airspeed_mps=13.0))
    assert python_plant.nodes.ap_enabled.get_double_value() == 0.0, "off unless asked for"


# every shipped JSBSim scenario gives identical frames (checked when this was written); here: calm, turbulent, the
# waypoints' line/arc joints, and the paper's law (exact sign: the loops saturate) from an untrimmed start at
# another rate with a throttle limit
@pytest.mark.parametrize("name, overrides", [
    ("paper-circle", []), ("circle-r40-wind-3mps-turbulence-seed1", []), ("waypoints", []),
    ("paper-circle", ["controller.mode=paper", "controller.elevator=theta", "initial.trimmed=false",
                      "initial.throttle=0.3", "limits.throttle_max=0.6", "rate_hz=240", "duration_s=20"]),
], ids=["paper-circle", "turbulence", "waypoints", "paper-law-untrimmed-240hz"])
def test_scenario_flights_are_identical_with_python_and_jsbsim_inner_loops(name, overrides):
    path = SCENARIO_DIR / f"{name}.yaml"
    a = run(load_scenario(path, [*overrides, "controller.inner_loops=python"]))
    b = run(load_scenario(path, [*overrides, "controller.inner_loops=jsbsim"]))
    assert list(a.frame.columns) == list(b.frame.columns)
    np.testing.assert_array_equal(b.frame.to_numpy(), a.frame.to_numpy())
    assert a.status == b.status and a.metrics["fault"] == b.metrics["fault"]


def test_the_inner_loops_run_in_jsbsim_by_default_and_in_python_for_the_tau_elevator():
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml").inner_loops == "jsbsim"
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml", ["controller.elevator=tau"]).inner_loops == "python"
    assert load_scenario(SCENARIO_DIR / "paper-circle.yaml", ["controller.inner_loops=python"]).inner_loops == "python"


def test_jsbsim_inner_loops_refuse_the_tau_elevator():
    from fwjsb.core.errors import InputError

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
