"""The rotor's spin-up before a flight trimmed through its twin (plants/jsbsim/plant.py, airframe_held and
_spin_rotor_up): the airframe held at its initial state, the rotor brought to its steady speed there, in long steps
and then at the flight's dt."""

import math

import pytest

import fwjsb
from fwjsb.flight.loop import FlightLoop
from fwjsb.plants.jsbsim import plant as plant_module


def _reset_plant(name="circle-r40-calm"):
    loop = FlightLoop(fwjsb.load(name, ["duration_s=1"]))
    assert loop.reset() is not None, loop.fault
    return loop.plant


def _drift_when_held(plant, seconds=2.0):
    """(relative change of the rotor's speed, change of the airspeed) over `seconds` more of the held spin-up at the
    flight's dt, the inner loops off (they would move the throttle)."""
    n = plant.nodes
    n.ap_enabled.set_double_value(0.0)
    with plant.airframe_held():
        rpm0, v0 = n.prop_rpm.get_double_value(), n.airspeed.get_double_value()
        for _ in range(round(seconds / plant.dt)):
            plant.fdm.run()
    return abs(n.prop_rpm.get_double_value() - rpm0) / rpm0, n.airspeed.get_double_value() - v0


def test_the_rotor_starts_at_its_steady_speed_and_the_integrators_are_put_back():
    plant = _reset_plant()
    n = plant.nodes
    kinds = [node.get_double_value() for node in (n.integrator_rotation_rate, n.integrator_translation_rate,
                                                  n.integrator_attitude, n.integrator_position)]
    assert kinds == [1.0, 3.0, 1.0, 4.0]  # uav3kg's (JSBSim's defaults): none of them left at 0 (held)
    rotor_change, airspeed_change = _drift_when_held(plant)
    assert rotor_change < 1e-7, f"the rotor was {rotor_change:.2g} of its speed from steady"
    assert airspeed_change == 0.0  # held: nothing integrates the airframe's state
    assert plant.nodes.prop_rpm.get_double_value() > 1000.0


def test_the_long_steps_end_where_the_flights_dt_ends(monkeypatch):
    at_long_steps = _reset_plant().nodes.prop_rpm.get_double_value()
    monkeypatch.setattr(plant_module, "SPIN_UP_STEP_S", 0.0)  # the flight's dt only
    at_dt = _reset_plant().nodes.prop_rpm.get_double_value()
    assert at_long_steps == pytest.approx(at_dt, rel=1e-8)


def test_a_step_too_long_for_the_rotor_ends_at_its_first_growing_overshoot_and_the_flights_dt_settles_it(monkeypatch):
    # 0.4 s is over twice uav3kg's rotor lag (~0.08 s): an Euler step that long oscillates and grows
    calls = []
    settle = plant_module.JSBSimPlant._settle_rotor

    def counted(self, max_steps, **kind):
        t0 = self.nodes.sim_time.get_double_value()
        settle(self, max_steps, **kind)
        calls.append(round((self.nodes.sim_time.get_double_value() - t0) / self.fdm.get_delta_t()))

    monkeypatch.setattr(plant_module, "SPIN_UP_STEP_S", 0.4)
    monkeypatch.setattr(plant_module.JSBSimPlant, "_settle_rotor", counted)
    plant = _reset_plant()
    assert len(calls) == 2 and calls[0] < 10, calls  # the long steps stopped early
    assert math.isfinite(plant.nodes.prop_rpm.get_double_value())
    rotor_change, _ = _drift_when_held(plant)
    assert rotor_change < 1e-7
    assert plant.fdm.get_delta_t() == plant.dt
