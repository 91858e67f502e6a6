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
def clean_registry():
    """The laws a test registers, and the plug-in modules it imports (and the modules of its temporary folder they
    import), forgotten after it."""
    import sys
    import tempfile

    from fwjsb.control import registry

    laws, plugins, modules = dict(registry.LAWS), set(registry._PLUGINS), set(sys.modules)
    yield
    for name in [n for n in registry.LAWS if n not in laws]:
        registry.unregister(name)
    for name in registry._PLUGINS - plugins:
        sys.modules.pop(name, None)
    registry._PLUGINS.intersection_update(plugins)
    for name in set(sys.modules) - modules:
        if (getattr(sys.modules[name], "__file__", None) or "").startswith(tempfile.gettempdir()):
            sys.modules.pop(name, None)


@pytest.fixture()
def plant():
    return JSBSimPlant("uav3kg", rate_hz=120)


def deg(x):
    return math.degrees(x)


__all__ = ["InitialState", "deg"]
