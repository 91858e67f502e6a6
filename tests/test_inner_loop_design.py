"""Inner-loop gains that follow from the airframe (fwjsb/inner/design.py), and bank and pitch steps of the loops
on the 6-DOF airplane settling within times derived from the design's closed-loop models."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fwjsb.airframe.model import RHO_SL, load_airframe
from fwjsb.core.states import Command
from fwjsb.inner.design import design
from fwjsb.plants.jsbsim.plant import InitialState, InnerLoopSettings, JSBSimPlant
from fwjsb.scenario.loader import scenario_from_data


def xml_of(variant: str) -> str:
    return str(scenario_from_data({"name": "a", "path": {"type": "circle"}, "aircraft_variant": variant})
               .airframe_xml())


def cruise_qbar(af) -> float:
    cl = float(af.cl_static(af.best_lift_to_drag_alpha_rad()))
    return 0.5 * RHO_SL * af.level_flight_airspeed_mps(cl) ** 2


def test_on_the_airframe_they_were_tuned_on_the_design_gives_back_the_hand_tuned_gains():
    af = load_airframe(xml_of("paper_inertia"))
    g = design(af, cruise_qbar(af))
    assert g.aileron["k_phi"] == pytest.approx(2.5, rel=0.02) and g.aileron["k_p"] == pytest.approx(0.05, abs=0.01)
    assert g.elevator["k_theta"] == pytest.approx(2.0, rel=0.02) and g.elevator["k_q"] == pytest.approx(0.6, rel=0.02)
    assert g.rudder["k_beta"] == pytest.approx(6.0)


def test_the_design_places_the_closed_loop_it_says():
    """The gains put back into the axis models give the target frequency and damping."""
    for variant in ("realistic", "paper_inertia"):
        af = load_airframe(xml_of(variant))
        g = design(af, cruise_qbar(af))
        r, p = g.roll, g.pitch
        assert math.sqrt(g.aileron["k_phi"] * r.control_power) == pytest.approx(r.frequency_rad_s, rel=1e-9)
        assert math.sqrt(p.stiffness + g.elevator["k_theta"] * p.control_power) == pytest.approx(p.frequency_rad_s,
                                                                                                   rel=1e-9)
        assert (p.rate_damping + g.elevator["k_q"] * p.control_power) / (2 * p.frequency_rad_s) == pytest.approx(
            p.damping, rel=1e-9)


def _entered_band(t, y, target, band, hold_s=0.5):
    """The first time after which |y - target| <= band for hold_s."""
    inside = np.abs(y - target) <= band
    n = int(round(hold_s / (t[1] - t[0])))
    for i in range(len(t) - n):
        if inside[i:i + n].all():
            return float(t[i])
    return math.inf


def _step(variant: str, bank_deg: float = 0.0, pitch_step_deg: float = 0.0, seconds: float = 4.0):
    plant = JSBSimPlant(xml_of(variant), 120.0, InnerLoopSettings(where="jsbsim"))
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    omega = 9.80665 * math.tan(math.radians(bank_deg)) / 13.0
    theta_d = trim.theta_rad + math.radians(pitch_step_deg)
    plant.apply(Command(trim.thrust_n, theta_d, 0.0, omega))
    t, phi, theta = [], [], []
    for _ in range(int(seconds * 120)):
        plant.advance(1)
        st = plant.observe()
        t.append(st.t_s)
        phi.append(st.phi_rad)
        theta.append(st.theta_rad)
    return plant, np.array(t), np.array(phi), np.array(theta), theta_d


@pytest.mark.parametrize("variant", ["realistic", "paper_inertia"])
def test_a_20_deg_bank_step_settles_within_the_designed_time(variant):
    plant, t, phi, _, _ = _step(variant, bank_deg=20.0)
    target = math.radians(20.0)
    settle = _entered_band(t, phi, target, 0.1 * target)
    assert settle <= 1.2 * plant.gains.roll.settling_time_s, (settle, plant.gains.roll)
    assert phi.max() - target < math.radians(3.0)  # the overdamped design barely overshoots


@pytest.mark.parametrize("variant", ["realistic", "paper_inertia"])
def test_a_3_deg_pitch_step_settles_within_twice_the_designed_time(variant):
    """Twice: the loop's model leaves out the flight path's response (gamma follows theta, alpha lags); after the
    fast response the speed bleeds off slowly (the phugoid, with the thrust held), which is not the pitch loop's."""
    plant, t, _, theta, theta_d = _step(variant, pitch_step_deg=3.0, seconds=3.0)
    settle = _entered_band(t, theta, theta_d, math.radians(0.3))
    assert settle <= 2.0 * plant.gains.pitch.settling_time_s, (settle, plant.gains.pitch)


def test_the_realistic_pitch_loop_is_faster_than_the_papers():
    fast = _step("realistic", pitch_step_deg=3.0, seconds=3.0)
    slow = _step("paper_inertia", pitch_step_deg=3.0, seconds=3.0)
    band = math.radians(0.3)
    assert _entered_band(fast[1], fast[3], fast[4], band) < _entered_band(slow[1], slow[3], slow[4], band)


@pytest.mark.parametrize("tau_s", [None, 0.4, 0.5])
def test_a_roll_time_constant_designs_the_bank_loop_for_it(tau_s):
    """controller.roll_time_constant_s (ArduPlane's RLL2SRV_TCONST 0.5 s, PX4's FW_R_TC 0.4 s; None: fwjsb's 0.316 s):
    a small bank step reaches 63 % of itself within 25 % of that time constant (the loop is second order, 2 zeta / w =
    tau, with ROLL_DAMPING kept), and slower loops are slower."""
    from fwjsb.inner.design import ROLL_DAMPING, ROLL_FREQUENCY_RAD_S

    plant = JSBSimPlant(xml_of("realistic"), 120.0, InnerLoopSettings(where="jsbsim", roll_time_constant_s=tau_s))
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    target = math.radians(5.0)
    plant.apply(Command(trim.thrust_n, trim.theta_rad, 0.0, 9.80665 * math.tan(target) / 13.0))
    t, phi = [], []
    for _ in range(240):
        plant.advance(1)
        st = plant.observe()
        t.append(st.t_s)
        phi.append(st.phi_rad)
    designed = tau_s if tau_s is not None else 2 * ROLL_DAMPING / ROLL_FREQUENCY_RAD_S
    rise = next(ti for ti, p in zip(t, phi, strict=True) if p >= 0.632 * target)
    assert plant.gains.roll.frequency_rad_s == pytest.approx(2 * ROLL_DAMPING / designed)
    assert rise == pytest.approx(designed, rel=0.25), (rise, designed)


def test_a_roll_time_constant_is_refused_where_there_is_no_bank_loop():
    from fwjsb.core.errors import InputError

    with pytest.raises(InputError, match="controller.roll_time_constant_s: the reduced plant has no bank loop"):
        scenario_from_data({"name": "a", "plant": "reduced", "path": {"type": "circle"},
                            "controller": {"roll_time_constant_s": 0.5}})
