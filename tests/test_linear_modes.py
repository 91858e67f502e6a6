"""The airplane's linear modes (JSBSim's FGLinearization, fwjsb/airframe/linear_modes.py) for both inertia variants,
within
documented bands; `fwjsb aircraft`; the inertia build-up and the variants; the physical rotor's trim."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from support.waiting import HANG_S

from fwjsb.outputs.aircraft_report import NAMES, condition

# Bands at 13 m/s, level (docs/aircraft.md's table; the linearisation of the shipped and the 0.2/0.45
# airframes gave 5.7/0.87 and 12.7/0.79 for the short period): measured value +-15 %.
BANDS = {
    "realistic": {"short period": (12.0, 0.78), "phugoid": (0.71, 0.18), "dutch roll": (5.0, 0.40),
                  "roll subsidence": 0.070},
    "paper_inertia": {"short period": (5.71, 0.87), "phugoid": (0.70, 0.12), "dutch roll": (3.47, 0.34),
                      "roll subsidence": 0.053},
}


@pytest.fixture(scope="module", params=sorted(BANDS))
def at_13(request):
    return request.param, condition("uav3kg", request.param, 13.0)


def test_every_mode_is_found_once(at_13):
    _, c = at_13
    assert sorted(m.name for m in c.modes) == sorted(NAMES)


def test_modes_are_within_their_bands(at_13):
    variant, c = at_13
    modes = {m.name: m for m in c.modes}
    for name, expected in BANDS[variant].items():
        m = modes[name]
        if isinstance(expected, tuple):
            assert m.frequency_rad_s == pytest.approx(expected[0], rel=0.15), (variant, name, m)
            assert m.damping == pytest.approx(expected[1], rel=0.15, abs=0.02), (variant, name, m)
        else:
            assert m.time_constant_s == pytest.approx(expected, rel=0.15), (variant, name, m)
    spiral = modes["spiral"]
    assert not spiral.stable and 5.0 < spiral.doubling_time_s < 30.0  # slow, as small airplanes' spirals are


def test_the_realistic_pitch_axis_is_about_twice_as_fast_as_the_papers():
    real = {m.name: m for m in condition("uav3kg", "realistic", 13.0).modes}
    paper = {m.name: m for m in condition("uav3kg", "paper_inertia", 13.0).modes}
    ratio = real["short period"].frequency_rad_s / paper["short period"].frequency_rad_s
    assert 1.8 < ratio < 2.4  # sqrt(1.0 / 0.222) = 2.1 for a pure inertia change of M_alpha / I_y


@pytest.mark.parametrize("airspeed", [9.0, 14.0, 20.0])
def test_trim_with_the_physical_rotor_at_the_envelopes_edges(airspeed):
    from fwjsb.plants.jsbsim.plant import InitialState, JSBSimPlant

    plant = JSBSimPlant("uav3kg", 120.0)
    assert plant.airframe.propeller.ixx_kg_m2 == pytest.approx(2.5e-4)
    trim = plant.reset(InitialState(airspeed_mps=airspeed))
    assert abs(trim.airspeed_mps - airspeed) < 0.01 and 0.0 < trim.throttle < 1.0
    v0 = plant.observe().v_mps
    plant.advance(240)  # 2 s of the physical airplane from the twin's trim: it stays trimmed
    st = plant.observe()
    assert abs(st.v_mps - v0) < 0.1 and abs(st.gamma_rad) < math.radians(1.0) and abs(st.phi_rad) < math.radians(1.0)


def test_the_xml_inertias_are_the_build_ups():
    from fwjsb.airframe.model import load_airframe
    from tools.inertia import build_up

    b, a = build_up(), load_airframe("uav3kg")
    assert b["mass_kg"] == pytest.approx(3.0) and b["cg_x_m"] == pytest.approx(0.30)
    assert (a.ixx_kg_m2, a.iyy_kg_m2, a.izz_kg_m2) == pytest.approx((b["ixx"], b["iyy"], b["izz"]), abs=1e-4)
    assert 0.15 < b["iyy"] < 0.3 and b["izz"] < b["ixx"] + b["iyy"]  # the class's range; the triangle inequality


def test_the_variant_is_selected_by_the_scenario():
    from fwjsb.airframe.model import load_airframe
    from fwjsb.scenario.loader import scenario_from_data

    jsb = scenario_from_data({"name": "a", "path": {"type": "circle"}})
    paper = scenario_from_data({"name": "a", "path": {"type": "circle"}, "aircraft_variant": "paper_inertia"})
    reduced = scenario_from_data({"name": "a", "plant": "reduced", "path": {"type": "circle"}})
    assert load_airframe(str(jsb.airframe_xml())).iyy_kg_m2 == pytest.approx(0.2216, abs=1e-4)
    assert load_airframe(str(paper.airframe_xml())).iyy_kg_m2 == 1.0
    assert reduced.airframe_variant == "paper_inertia"  # the paper fixes the point-mass model's I_y


def test_fwjsb_aircraft_prints_the_trim_and_the_modes():
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "aircraft", "uav3kg", "--airspeed", "15"],
                       capture_output=True, text=True, timeout=HANG_S)
    assert r.returncode == 0, r.stderr
    assert "trimmed at 15 m/s" in r.stdout and "short period" in r.stdout and "spiral" in r.stdout
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "aircraft", "uav3kg", "--airspeed", "100"],
                       capture_output=True, text=True, timeout=HANG_S)
    assert r.returncode == 2 and "--airspeed: must be within 5-40" in r.stderr
