"""Airframe uncertainty (the scenario's `uncertainty:` block) and the discrete gust (`environment.gust`): each factor
does in JSBSim what its key says, measured on JSBSim's own forces, weights and winds; the defaults change nothing,
bit for bit; bad values are one located line."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from fwjsb.airframe.model import load_airframe
from fwjsb.airframe.uncertainty_xml import add_uncertainty_machinery
from fwjsb.airframe.variants import variant_xml
from fwjsb.core.errors import InputError
from fwjsb.core.resources import AIRCRAFT_DIR, SCENARIO_DIR
from fwjsb.core.states import Command
from fwjsb.flight.loop import run
from fwjsb.plants.factory import make_plant
from fwjsb.plants.jsbsim.plant import InitialState, JSBSimPlant
from fwjsb.plants.reduced import ReducedPlant
from fwjsb.plants.uncertainty import AirframeUncertainty
from fwjsb.scenario.loader import load_scenario, scenario_from_data

FT = 0.3048
CIRCLE = {"name": "u", "path": {"type": "circle", "radius_m": 40.0}, "initial": {"x_m": 0.0, "y_m": -40.0,
                                                                                "heading_deg": 90.0}}


def _trimmed(**factors) -> tuple[JSBSimPlant, object]:
    plant = JSBSimPlant("uav3kg", 120, uncertainty=AirframeUncertainty(**factors))
    return plant, plant.reset(InitialState(airspeed_mps=13.0))


def _at_fixed_state(**factors) -> JSBSimPlant:
    """13 m/s, alpha 6 deg, throttle 0.6, the rotor spun up for 0.5 s with the airframe held at that state (run_ic
    before every step): every airplane at the same state, its rotor at the same speed."""
    plant = JSBSimPlant("uav3kg", 120, uncertainty=AirframeUncertainty(**factors))
    initial = InitialState(airspeed_mps=13.0, trimmed=False, throttle=0.6)
    plant.reset(initial)
    hold = (initial.x_m, initial.y_m, initial.h_m, initial.airspeed_mps, initial.psi_rad, initial.gamma_rad,
            math.radians(6.0))
    for _ in range(60):
        plant.adapter.set_initial_conditions(*hold)
        plant.fdm.run_ic()
        plant.fdm.run()
    plant.adapter.set_initial_conditions(*hold)
    plant.fdm.run_ic()
    return plant


def _value(plant, name: str) -> float:
    return getattr(plant.nodes, name).get_double_value()


# --- mass --------------------------------------------------------------------------------------------------------
def test_mass_scale_1_1_weighs_1_1x_in_jsbsim_keeps_cg_and_inertias_and_trims_at_a_higher_alpha():
    nominal, trim0 = _trimmed()
    heavy, trim1 = _trimmed(mass_scale=1.1)
    ratio = _value(heavy, "weight") / _value(nominal, "weight")
    assert ratio == pytest.approx(1.1, abs=1e-5), f"weight ratio {ratio:.7f}"  # the massless battery tank: 1.5e-6
    for node in ("ixx", "iyy", "izz"):
        inertia = heavy.fdm[f"inertia/{node}-slugs_ft2"], nominal.fdm[f"inertia/{node}-slugs_ft2"]
        assert inertia[0] == pytest.approx(inertia[1], rel=1e-12), f"{node}: {inertia}"
    assert heavy.fdm["inertia/cg-x-in"] == pytest.approx(nominal.fdm["inertia/cg-x-in"], abs=1e-9)
    # same airspeed, 1.1x the weight: C_L 1.1x (the thrust's lift share moves it by < 1 %), alpha up
    d_alpha = math.degrees(trim1.alpha_rad - trim0.alpha_rad)
    assert 0.4 < d_alpha < 0.8, f"trimmed alpha {math.degrees(trim0.alpha_rad):.3f} -> " \
        f"{math.degrees(trim1.alpha_rad):.3f} deg"
    cl = [p.nodes.xml_cl_total.get_double_value() for p in (nominal, heavy)]
    assert cl[1] / cl[0] == pytest.approx(1.1, rel=0.01), f"trimmed C_L {cl}"


def test_mass_scale_below_1_is_a_negative_point_mass_that_jsbsim_accepts():
    light = _at_fixed_state(mass_scale=0.5)
    nominal = _at_fixed_state()
    assert _value(light, "unc_mass") == pytest.approx(-0.5 * _value(light, "empty_weight"), rel=1e-15)
    assert _value(light, "weight") / _value(nominal, "weight") == pytest.approx(0.5, abs=1e-5)
    assert light.fdm["inertia/mass-slugs"] > 0


def test_the_uncertainty_point_mass_sits_at_the_cg_of_the_xml():
    text = add_uncertainty_machinery((AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml").read_text())
    mb = ET.fromstring(text).find("mass_balance")
    cg = mb.find("location[@name='CG']")
    pm = mb.find("pointmass/location")
    assert [float(cg.find(a).text) for a in "xyz"] == [float(pm.find(a).text) for a in "xyz"]
    assert cg.get("unit") == pm.get("unit") and float(mb.find("pointmass/weight").text) == 0.0


# --- aerodynamics ------------------------------------------------------------------------------------------------
def test_drag_scale_1_2_gives_1_2x_jsbsims_drag_at_the_same_state():
    nominal, scaled = _at_fixed_state(), _at_fixed_state(drag_scale=1.2)
    assert _value(scaled, "alpha") == _value(nominal, "alpha") and _value(scaled, "qbar") == _value(nominal, "qbar")
    ratio = _value(scaled, "drag_force") / _value(nominal, "drag_force")
    assert ratio == pytest.approx(1.2, rel=1e-12), f"drag ratio {ratio!r}"
    assert _value(scaled, "unc_drag") == pytest.approx(0.2 * _value(nominal, "drag_force"), rel=1e-12)


def test_lift_scale_0_8_gives_0_8x_jsbsims_lift_at_the_same_state():
    nominal, scaled = _at_fixed_state(), _at_fixed_state(lift_scale=0.8)
    total = _value(scaled, "lift_force") + _value(scaled, "unc_lift")
    lift_fz = scaled.fdm["forces/fwz-aero-lbs"] / nominal.fdm["forces/fwz-aero-lbs"]  # JSBSim's wind-axis force
    assert total / _value(nominal, "lift_force") == pytest.approx(0.8, rel=1e-12)
    assert lift_fz == pytest.approx(0.8, rel=1e-9), f"wind-axis lift ratio {lift_fz!r}"


def test_cm_offset_is_qbar_s_cbar_in_the_pitch_axis_and_shifts_the_trimmed_elevator():
    fixed = _at_fixed_state(cm_offset=0.02)
    qsc = _value(fixed, "qbar") * 0.60 / FT**2 * 0.30 / FT  # lbf ft: qbar S cbar
    assert _value(fixed, "unc_pitch") == pytest.approx(0.02 * qsc, rel=1e-6)
    nominal, trim0 = _trimmed()
    offset, trim1 = _trimmed(cm_offset=0.02)
    # the nose-up +0.02 is trimmed by the elevator, more nose down: Cm_de d_elevator + Cm_alpha d_alpha + 0.02 = 0
    # (alpha moves a little with the elevator's lift)
    af = load_airframe("uav3kg")
    d_elevator = _value(offset, "elevator_pos") - _value(nominal, "elevator_pos")
    d_alpha = trim1.alpha_rad - trim0.alpha_rad
    assert d_elevator == pytest.approx(-(0.02 + af.cm_alpha * d_alpha) / af.cm_de, rel=0.01), \
        f"trimmed elevator shift {d_elevator:.5f} rad with alpha {math.degrees(d_alpha):+.3f} deg"
    assert d_elevator > 0.02 and trim1.elevator > trim0.elevator + 0.04


# --- propulsion ----------------------------------------------------------------------------------------------------
def test_propeller_efficiency_0_9_pushes_0_9x_the_thrust_at_the_same_rotor_state():
    nominal, scaled = _at_fixed_state(), _at_fixed_state(propeller_efficiency=0.9)
    thrust = _value(scaled, "thrust")
    assert thrust > 0.5
    push = thrust + _value(scaled, "external_force_x")
    assert push / thrust == pytest.approx(0.9, rel=1e-12)
    # the rotor's state, its torque and current, as the nominal propeller's at this throttle and airspeed
    for node in ("prop_rpm", "motor_current", "thrust"):
        assert _value(scaled, node) == pytest.approx(_value(nominal, node), rel=1e-4), node
    assert scaled.fdm["moments/m-external-lbsft"] == 0.0  # along the thrust line, through the CG
    # trimmed, the propeller model's thrust is 1/0.9 of what the nominal airplane needs
    _, trim0 = _trimmed()
    _, trim1 = _trimmed(propeller_efficiency=0.9)
    assert 0.9 * trim1.thrust_n == pytest.approx(trim0.thrust_n, rel=1e-3)


@pytest.mark.parametrize("where", ["jsbsim", "python"])
def test_motor_efficiency_0_9_gives_the_motor_0_9x_the_command(where):
    from fwjsb.plants.jsbsim.plant import InnerLoopSettings

    plant = JSBSimPlant("uav3kg", 120, InnerLoopSettings(where=where),
                        uncertainty=AirframeUncertainty(motor_efficiency=0.9))
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    plant.apply(Command(thrust_n=trim.thrust_n + 0.5, theta_d_rad=trim.theta_rad, tau_n_m=0.0, omega_rad_s=0.0))
    assert plant.advance(60)
    cmd, pos = _value(plant, "throttle_cmd"), _value(plant, "throttle_pos")
    assert 0.3 < cmd < 1.0 and pos == 0.9 * cmd, (cmd, pos)
    power, current, _, _ = plant.power_state()  # what the motor sees: pos x max volts x current
    assert power == pytest.approx(pos * plant.airframe.motor.max_volts * current, rel=1e-15)
    _, trim0 = _trimmed()
    assert 0.9 * trim.throttle == pytest.approx(trim0.throttle, rel=1e-6)  # the same voltage at the same trim


# --- the defaults: the nominal airplane, bit for bit -----------------------------------------------------------------
def test_the_nominal_airplane_flies_the_shipped_file_which_carries_no_uncertainty_entries():
    """Issue 27: the entries add exactly 0 at the nominal factors, so the shipped file leaves them out (JSBSim would
    evaluate them at every step) and only an uncertain airplane's copy carries them."""
    shipped = (AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml").read_text()
    assert "fwjsb/uncertainty" not in shipped and "<pointmass" not in shipped and "<external_reactions" not in shipped
    nominal = JSBSimPlant("uav3kg", 120)
    assert nominal.nodes.unc_lift is None and nominal.nodes.unc_mass is None
    assert JSBSimPlant("uav3kg", 120, uncertainty=AirframeUncertainty(drag_scale=1.1)).nodes.unc_drag is not None


def test_the_uncertainty_entries_at_their_nominal_values_add_exactly_nothing_in_flight():
    """The same airplane from the copy with the entries (left at the values the copy declares) and from the shipped
    file: the same series bit for bit, and every entry 0."""
    machinery = variant_xml(AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml", uncertainty=True)
    series = []
    for aircraft in ("uav3kg", str(machinery)):
        plant = JSBSimPlant(aircraft, 120)
        trim = plant.reset(InitialState(airspeed_mps=13.0))
        plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad + 0.05, tau_n_m=0.0, omega_rad_s=0.2))
        rows = []
        for _ in range(20):
            plant.advance(6)
            rows.append(plant.observe())
            if aircraft != "uav3kg":
                for name in ("aero/force/lift_uncertainty", "aero/force/drag_uncertainty",
                             "aero/moment/pitch_uncertainty", "forces/fbx-external-lbs",
                             "inertia/pointmass-weight-lbs"):
                    assert plant.fdm[name] == 0.0, name
                assert plant.fdm["fcs/throttle-pos-norm"] == plant.fdm["fcs/throttle-cmd-norm"]
        series.append(rows)
    assert series[0] == series[1]


@pytest.mark.parametrize("name", ["circle-r40-calm", "paper-circle-literal", "paper-sec4-reduced"])
def test_uncertainty_keys_at_their_defaults_fly_the_same_flight_bit_for_bit(name):
    """The shipped scenario against itself with every key written at its default (JSBSim's inner loops, the Python
    loops with the paper's torque, the point-mass plant). tests/test_golden.py holds the flights to before."""
    path, short = SCENARIO_DIR / f"{name}.yaml", ["duration_s=5"]
    defaults = [f"uncertainty.{key}={value}" for key, value in (
        ("mass_scale", 1.0), ("lift_scale", 1.0), ("drag_scale", 1.0), ("cm_offset", 0.0),
        ("propeller_efficiency", 1.0), ("motor_efficiency", 1.0))]
    a, b = run(load_scenario(path, short)).frame, run(load_scenario(path, short + defaults)).frame
    assert len(a) == len(b) > 100 and list(a.columns) == list(b.columns)
    differ = [c for c in a.columns if not np.array_equal(a[c].to_numpy(), b[c].to_numpy(), equal_nan=True)]
    assert not differ, f"columns that differ: {differ}"


def test_a_heavier_draggier_airplane_needs_more_throttle_from_the_same_law():
    path, short = SCENARIO_DIR / "circle-r40-calm.yaml", ["duration_s=5"]
    nominal = run(load_scenario(path, short)).frame
    truth = run(load_scenario(path, [*short, "uncertainty.mass_scale=1.3", "uncertainty.drag_scale=1.5"])).frame
    more = truth["throttle"].mean() - nominal["throttle"].mean()
    assert more > 0.05, f"mean throttle {nominal['throttle'].mean():.3f} -> {truth['throttle'].mean():.3f}"


def test_the_point_mass_plant_flies_mass_lift_and_drag():
    af = load_airframe("uav3kg")
    x = (13.0, 0.02, 0.12, 0.0, 0.0, 0.0, 0.0, 100.0)
    cmd = Command(thrust_n=2.5, theta_d_rad=0.0, tau_n_m=0.0, omega_rad_s=0.0)
    lift, drag = af.lift_drag_n(0.10, 13.0)
    nominal = ReducedPlant(af, 100).derivatives(0.0, x, cmd)
    scaled = ReducedPlant(af, 100, uncertainty=AirframeUncertainty(mass_scale=1.2, drag_scale=1.5,
                                                                    lift_scale=0.9)).derivatives(0.0, x, cmd)
    m = af.mass_kg
    v_dot = (2.5 * math.cos(0.10) - 1.5 * drag - 1.2 * m * 9.80665 * math.sin(0.02)) / (1.2 * m)
    gamma_dot = (2.5 * math.sin(0.10) + 0.9 * lift - 1.2 * m * 9.80665 * math.cos(0.02)) / (1.2 * m * 13.0)
    assert scaled[0] == pytest.approx(v_dot, rel=1e-12) and scaled[1] == pytest.approx(gamma_dot, rel=1e-12)
    assert scaled[0] != nominal[0]
    with pytest.raises(InputError, match="uncertainty: the point-mass plant has no pitching moment"):
        ReducedPlant(af, 100, uncertainty=AirframeUncertainty(cm_offset=0.01))


# --- the gust --------------------------------------------------------------------------------------------------------
def test_a_4mps_gust_from_270_blows_east_as_1_minus_cos_from_its_start():
    sc = scenario_from_data({**CIRCLE, "duration_s": 10.0, "environment": {
        "wind": {"speed_mps": 2.0, "from_deg": 0.0},  # a north wind under it: the gust adds to the steady wind
        "gust": {"amplitude_mps": 4.0, "from_deg": 270.0, "start_s": 2.0, "length_s": 3.0}}})
    plant, _ = make_plant(sc, load_airframe("uav3kg"))
    t, wind = [], []
    for _ in range(6 * 120):
        assert plant.advance(1)
        t.append(plant.t_s)
        wind.append([_value(plant, f"total_wind_{c}") * FT for c in ("north", "east", "down")])
    t, wind = np.array(t), np.array(wind)
    inside = (t >= 2.0) & (t <= 5.0)
    expected = np.where(inside, 0.5 * 4.0 * (1.0 - np.cos(2.0 * np.pi * (t - 2.0) / 3.0)), 0.0)
    error = np.max(np.abs(wind[:, 1] - expected))
    assert error < 1e-9, f"east wind off the 1 - cos profile by {error:.3g} m/s"
    assert np.max(np.abs(wind[:, 0] + 2.0)) < 1e-9 and np.max(np.abs(wind[:, 2])) < 1e-9  # steady north wind only
    assert np.all(np.abs(wind[t < 2.0 + 1e-9, 1]) < 1e-12) and np.all(np.abs(wind[t > 5.0, 1]) < 1e-12)
    assert wind[np.argmin(np.abs(t - 3.5)), 1] == pytest.approx(4.0, rel=1e-12)  # the peak, halfway


def test_gust_directions_follow_the_wind_convention():
    def to(from_deg):
        return scenario_from_data({**CIRCLE, "environment": {"gust": {
            "amplitude_mps": 3.0, "from_deg": from_deg, "start_s": 1.0, "length_s": 2.0}}}).environment.gust.to_ned

    assert to(0.0) == (-1.0, 0.0, 0.0) and to(270.0) == (0.0, 1.0, 0.0) and to(-90.0) == (0.0, 1.0, 0.0)
    assert to(45.0) == pytest.approx((-math.sqrt(0.5), -math.sqrt(0.5), 0.0))


# --- bad values ------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("extra", "message"), [
    ({"uncertainty": {"mass_scale": 3}}, "uncertainty.mass_scale: must be <= 2, got 3"),
    ({"uncertainty": {"drag_scale": 0.2}}, "uncertainty.drag_scale: must be >= 0.5, got 0.2"),
    ({"uncertainty": {"lift_scale": True}}, "uncertainty.lift_scale: must be a number, got True"),
    ({"uncertainty": {"cm_ofset": 0.01}}, "uncertainty.cm_ofset: unknown key (did you mean cm_offset?)"),
    ({"uncertainty": {"cm_offset": 0.01}, "plant": "reduced"}, "uncertainty.cm_offset: the point-mass plant takes"),
    ({"uncertainty": {"motor_efficiency": 0.9}, "plant": "reduced"}, "uncertainty.motor_efficiency: the point-mass"),
    ({"environment": {"gust": {"amplitude_mps": 0, "from_deg": 0, "start_s": 1, "length_s": 2}}},
     "environment.gust.amplitude_mps: must be > 0, got 0"),
    ({"environment": {"gust": {"amplitude_mps": 3, "from_deg": 0, "start_s": 1}}},
     "environment.gust.length_s: missing (required)"),
    ({"environment": {"gust": {"amplitude_mps": 3, "from_deg": 0, "start_s": 1, "length_s": 61}}},
     "environment.gust.length_s: must be <= 60, got 61"),
    ({"environment": {"gust": {"amplitude_mps": 3, "from_deg": 0, "start_s": 60, "length_s": 2}}},
     "environment.gust.start_s: 60 s is at or after the end of the flight (duration_s 60 s)"),
    ({"environment": {"gust": {"amplitude_mps": 3, "from_deg": 0, "start_s": 1, "length_s": 2}}, "plant": "reduced"},
     "environment.gust: the point-mass plant (eq. model_lateral) has no air mass"),
])
def test_bad_uncertainty_and_gust_values_are_one_located_line(extra, message):
    with pytest.raises(InputError) as e:
        scenario_from_data({**CIRCLE, **extra})
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_bad_value_in_a_file_names_its_line(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: u\npath: {type: circle}\nuncertainty:\n  lift_scale: 1.1\n  mass_scale: 3\n")
    with pytest.raises(InputError, match=r"s.yaml: line 5: uncertainty.mass_scale: must be <= 2, got 3$"):
        load_scenario(f)
