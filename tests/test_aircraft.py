"""The 3 kg airplane: it loads in plain JSBSim, trims across its envelope, and the inner loops fly it."""

import math

import jsbsim
import numpy as np
import pytest

from fwjsb.core.resources import PACKAGE_DIR
from fwjsb.core.states import Command
from fwjsb.inner.bank_from_yaw_rate import yaw_rate_from_bank
from fwjsb.plants.jsbsim.plant import InitialState

FT = 0.3048


def _plain_jsbsim(airspeed_mps: float, root=PACKAGE_DIR) -> jsbsim.FGFDMExec:
    """The shipped airplane in plain JSBSim (PACKAGE_DIR is only the folder holding aircraft/uav3kg/), at 100 m."""
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(root))
    assert fdm.load_model("uav3kg"), "plain JSBSim could not load aircraft/uav3kg"
    fdm.set_dt(1 / 120)
    fdm["ic/h-sl-ft"] = 100 / FT
    fdm["ic/vt-fps"] = airspeed_mps / FT
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    return fdm


@pytest.mark.parametrize("airspeed", list(range(9, 21)))
def test_plain_jsbsim_trims_the_shipped_uav3kg_from_9_to_20_mps(airspeed):
    """Users load the XML in JSBSim scripts and FlightGear: JSBSim's own full trim converges at every 1 m/s of the
    envelope, in level flight, with the throttle inside its range and a positive angle of attack."""
    fdm = _plain_jsbsim(airspeed)
    fdm.do_trim(1)
    assert fdm["velocities/vt-fps"] * FT == pytest.approx(airspeed, abs=0.05)
    assert abs(fdm["flight-path/gamma-deg"]) < 0.01
    assert 0.0 < fdm["fcs/throttle-cmd-norm"] < 1.0
    assert 0.0 < fdm["aero/alpha-deg"] < 14.0


def test_uav3kg_flies_in_plain_jsbsim_from_its_trim():
    """Trimmed at 13 m/s by JSBSim and left alone, it keeps flying: 5 s later near its speed and height."""
    fdm = _plain_jsbsim(13.0)
    fdm.do_trim(1)
    for _ in range(600):
        assert fdm.run()
    assert 12.0 < fdm["velocities/vt-fps"] * FT < 14.0
    assert fdm["position/h-sl-ft"] * FT == pytest.approx(100.0, abs=5.0)


def test_jsbsims_trim_fails_with_the_physical_rotor_so_fwjsb_flies_it_after_trimming_the_file():
    """The reason the file's <ixx> is not the physical rotor (docs/aircraft.md): with <physical_ixx> in its place
    JSBSim's trim diverges. If it ever converges, the file can carry the physical rotor alone."""
    from fwjsb.airframe.model import aircraft_xml_path, load_airframe
    from fwjsb.airframe.variants import variant_xml

    prop = load_airframe("uav3kg").propeller
    assert prop.ixx_kg_m2 == pytest.approx(2.5e-4) and prop.jsbsim_ixx_kg_m2 == pytest.approx(1.0e-3)
    physical = variant_xml(aircraft_xml_path("uav3kg"), rotor_ixx_kg_m2=prop.ixx_kg_m2)
    fdm = _plain_jsbsim(13.0, root=physical.parent.parent.parent)
    with pytest.raises(jsbsim.TrimFailureError):
        fdm.do_trim(1)


@pytest.mark.parametrize("airspeed", list(range(9, 21)))
def test_trim_succeeds_at_every_1mps_from_9_to_20(plant, airspeed):
    trim = plant.reset(InitialState(airspeed_mps=airspeed))
    assert abs(trim.airspeed_mps - airspeed) < 0.01
    assert 0.0 < trim.throttle < 1.0, f"throttle {trim.throttle:.3f} at {airspeed} m/s"
    assert -1.0 < trim.elevator < 1.0
    assert abs(trim.gamma_rad) < 1e-4
    assert trim.lift_to_drag > 5.0, f"L/D {trim.lift_to_drag:.2f} at {airspeed} m/s"


def test_trim_alpha_at_design_airspeed_is_between_5_and_7_deg(plant, design_airspeed):
    trim = plant.reset(InitialState(airspeed_mps=design_airspeed))
    alpha = math.degrees(trim.alpha_rad)
    assert 5.0 <= alpha <= 7.0, f"trim alpha {alpha:.2f} deg at the design airspeed {design_airspeed:.2f} m/s"
    assert trim.lift_to_drag > 9.5, f"L/D at cruise {trim.lift_to_drag:.2f}"


def test_steady_climb_trims_at_3_deg(plant):
    trim = plant.reset(InitialState(airspeed_mps=13.0, gamma_rad=math.radians(3.0)))
    assert abs(math.degrees(trim.gamma_rad) - 3.0) < 0.05
    level = plant.reset(InitialState(airspeed_mps=13.0))
    assert trim.throttle > level.throttle + 0.02, "climbing must need more throttle than level flight"


def test_trimmed_level_flight_30s_holds_altitude_airspeed_heading(plant, design_airspeed):
    trim = plant.reset(InitialState(airspeed_mps=design_airspeed, h_m=100.0, psi_rad=0.0))
    plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad, tau_n_m=0.0, omega_rad_s=0.0))
    worst = {"h": 0.0, "v": 0.0, "psi": 0.0}
    for _ in range(30 * 120):
        assert plant.step()
        s = plant.observe()
        worst["h"] = max(worst["h"], abs(s.h_m - 100.0))
        worst["v"] = max(worst["v"], abs(s.v_mps - design_airspeed))
        worst["psi"] = max(worst["psi"], abs(math.degrees(math.remainder(s.psi_rad, 2 * math.pi))))
    assert worst["h"] < 1.0, f"altitude wandered {worst['h']:.3f} m"
    assert worst["v"] < 0.2, f"airspeed wandered {worst['v']:.3f} m/s"
    assert worst["psi"] < 2.0, f"heading wandered {worst['psi']:.3f} deg"


def test_bank_30deg_command_reached_within_2deg_in_2s_without_overshoot_or_sideslip(plant, design_airspeed):
    v = design_airspeed
    trim = plant.reset(InitialState(airspeed_mps=v))
    plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad, tau_n_m=0.0,
                        omega_rad_s=yaw_rate_from_bank(math.radians(30.0), v)))
    phi, beta = [], []
    for _ in range(5 * 120):
        plant.step()
        s = plant.observe()
        phi.append(math.degrees(s.phi_rad))
        beta.append(math.degrees(s.beta_rad))
    phi = np.array(phi)
    t = np.arange(1, len(phi) + 1) / 120
    outside = np.nonzero(np.abs(phi - 30.0) > 2.0)[0]
    settle = t[outside[-1]] if outside.size else 0.0
    assert settle < 2.0, f"bank stays within 2 deg of 30 only after {settle:.2f} s"
    assert phi.max() < 36.0, f"bank overshoot to {phi.max():.1f} deg"
    assert np.abs(beta).max() < 2.0, f"sideslip reached {np.abs(beta).max():.2f} deg"


def test_adapter_states_agree_with_independently_converted_properties(plant):
    trim = plant.reset(InitialState(airspeed_mps=14.0, psi_rad=math.radians(30.0)))
    plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad, tau_n_m=0.0, omega_rad_s=0.0))
    for _ in range(240):
        plant.step()
    s = plant.observe()
    fdm = plant.fdm
    assert s.v_mps == pytest.approx(fdm["velocities/vt-fps"] * FT, rel=1e-12)
    assert s.h_m == pytest.approx(fdm["position/h-sl-meters"], abs=1e-6)
    assert s.theta_rad == pytest.approx(fdm["attitude/theta-deg"] * math.pi / 180, abs=1e-9)
    assert math.degrees(abs(s.alpha_rad - (s.theta_rad - s.gamma_rad))) < 0.5, "alpha != theta - gamma wings level"
    assert s.ground_speed_mps == pytest.approx(s.v_mps, abs=0.01), "ground speed != airspeed with no wind"
    assert abs(math.remainder(s.course_rad - s.psi_rad, 2 * math.pi)) < math.radians(0.5), "course != heading"
    dist = math.hypot(fdm["position/distance-from-start-lat-mt"], fdm["position/distance-from-start-lon-mt"])
    assert math.hypot(s.x_m, s.y_m) == pytest.approx(dist, rel=2e-3), "local position vs JSBSim's own distance"


def test_x_north_y_east_positions_follow_heading(plant):
    trim = plant.reset(InitialState(airspeed_mps=13.0, psi_rad=math.radians(90.0)))
    plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad, tau_n_m=0.0, omega_rad_s=0.0))
    for _ in range(10 * 120):
        plant.step()
    s = plant.observe()
    assert s.y_m == pytest.approx(130.0, rel=0.02), f"flying east 10 s at 13 m/s reached y = {s.y_m:.1f} m"
    assert abs(s.x_m) < 5.0


def test_the_trim_table_in_docs_is_current():
    from fwjsb.outputs.markdown import read_block
    from tools.trim_table import DOC, trim_table

    assert read_block(DOC, "trim-table") == trim_table().strip(), "run: python -m tools.trim_table"
