import math

import pytest

from fwjsb.airframe.model import load_airframe
from fwjsb.plants.jsbsim.plant import InitialState, JSBSimPlant

# Scenario files the tests read on purpose (invalid ones, and flights that must fault), not tests of their own for
# fwjsb's pytest plugin (fwjsb/testing/pytest_plugin.py), which collects the shipped fwjsb/scenarios/ (pyproject
# testpaths).
collect_ignore_glob = ["bad_scenarios/*", "fault_scenarios/*", "golden/*"]


@pytest.fixture(scope="session")
def airframe():
    return load_airframe("uav3kg")


@pytest.fixture(scope="session")
def design_airspeed(airframe):
    """The cruise airspeed: level flight at the best-L/D alpha (12.9 m/s)."""
    return airframe.level_flight_airspeed_mps(float(airframe.cl_static(airframe.best_lift_to_drag_alpha_rad())))


@pytest.fixture()
def plant():
    return JSBSimPlant("uav3kg", rate_hz=120)


def deg(x):
    return math.degrees(x)


__all__ = ["InitialState", "deg"]
