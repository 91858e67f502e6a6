"""fwjsb's own model of the airplane (fwjsb.airframe.model, read from the XML) agrees with what JSBSim computes."""

import math

import pytest

from fwjsb.airframe.model import load_airframe
from fwjsb.core.errors import InputError, TrimError
from fwjsb.core.resources import AIRCRAFT_DIR
from fwjsb.core.states import Command
from fwjsb.plants.jsbsim.adapter import LBF_TO_N
from fwjsb.plants.jsbsim.plant import InitialState, JSBSimPlant


def test_lift_and_drag_from_airframe_equal_jsbsim_at_trim(plant):
    af = plant.airframe
    for v in (10.0, 13.0, 18.0):
        plant.reset(InitialState(airspeed_mps=v))
        alpha = plant.nodes.alpha.get_double_value()
        rho = plant.adapter.air_density_kg_m3()
        lift, _ = af.lift_drag_n(alpha, v, rho)
        de = plant.nodes.elevator_pos.get_double_value()
        qs = 0.5 * rho * v * v * af.wing_area_m2
        lift_with_elevator = lift + qs * af.cl_de * de
        cl_total = lift_with_elevator / qs
        jsb_lift = plant.nodes.lift_force.get_double_value() * LBF_TO_N
        jsb_drag = plant.nodes.drag_force.get_double_value() * LBF_TO_N
        assert lift_with_elevator == pytest.approx(jsb_lift, rel=2e-3), f"lift at {v} m/s"
        # JSBSim's drag also has the elevator's lift and drag (0.1-4 %); the paper's D leaves them out
        drag_with_elevator = qs * (af.cd(alpha, cl_total) + af.cd_de * abs(de))
        assert drag_with_elevator == pytest.approx(jsb_drag, rel=2e-3), f"drag at {v} m/s"


def test_best_lift_to_drag_alpha_is_6_deg_and_stall_past_it(airframe):
    assert math.degrees(airframe.best_lift_to_drag_alpha_rad()) == pytest.approx(6.0, abs=0.2)
    assert airframe.cl_static(0.0) == 0.0, "symmetric wing: C_L0 = 0"
    a = airframe.stall_alpha_rad
    assert airframe.cl_static(a + math.radians(5)) < airframe.cl_static(a), "lift falls past the stall"
    cl_post = float(airframe.cl_static(a + math.radians(5)))
    cl_pre = float(airframe.cl_static(math.radians(10)))
    assert airframe.cd(a + math.radians(5), cl_post) > 2 * airframe.cd(math.radians(10), cl_pre), "drag rises"


def test_steady_thrust_model_matches_jsbsim_motor_and_propeller(plant):
    af = plant.airframe
    for v in (10.0, 13.0, 16.0):
        trim = plant.reset(InitialState(airspeed_mps=v))
        model = af.steady_thrust_n(trim.throttle, v, plant.adapter.air_density_kg_m3())
        assert model == pytest.approx(trim.thrust_n, rel=0.05, abs=0.1), f"thrust at {v} m/s"


def test_thrust_falls_with_airspeed_at_fixed_throttle(airframe):
    thrusts = [airframe.steady_thrust_n(0.8, v) for v in (0.0, 5.0, 10.0, 15.0, 20.0)]
    assert all(a > b for a, b in zip(thrusts, thrusts[1:], strict=False)), f"thrust vs airspeed: {thrusts}"


def test_thrust_lags_a_throttle_step(plant):
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    plant.inner = plant.inner.__class__(throttle_min=trim.throttle + 0.2, throttle_max=trim.throttle + 0.2)
    plant.apply(Command(thrust_n=trim.thrust_n, theta_d_rad=trim.theta_rad, tau_n_m=0.0, omega_rad_s=0.0))
    thrust = []
    for _ in range(120):
        plant.step()
        thrust.append(plant.nodes.thrust.get_double_value() * LBF_TO_N)
    rise = (thrust[5] - trim.thrust_n) / (thrust[-1] - trim.thrust_n)
    assert 0.0 < rise < 0.5, f"thrust rose {100 * rise:.0f} % of its step in 1/24 s: no rotor lag"
    assert thrust[-1] > trim.thrust_n + 2.0


def test_unknown_aircraft_is_one_clear_input_error():
    with pytest.raises(InputError, match="unknown aircraft 'nosuch'") as e:
        JSBSimPlant("nosuch")
    assert "\n" not in str(e.value)


def test_malformed_aircraft_xml_is_one_clear_input_error(tmp_path):
    folder = tmp_path / "aircraft" / "broken"
    folder.mkdir(parents=True)
    (folder / "broken.xml").write_text("<fdm_config name='broken'><metrics></fdm_config>")
    with pytest.raises(InputError, match="malformed XML") as e:
        load_airframe(str(folder / "broken.xml"))
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("airspeed", [4.0, 45.0])
def test_airspeed_outside_the_trim_envelope_is_one_clear_trim_error(plant, airspeed):
    with pytest.raises(TrimError, match="cannot trim") as e:
        plant.reset(InitialState(airspeed_mps=airspeed))
    assert "\n" not in str(e.value)


def test_fast_scalar_aerodynamics_equal_the_numpy_reference(airframe):
    """lift_drag_n (the controller's fast path, pure-Python interpolation) against np.interp."""
    import numpy as np

    from fwjsb.airframe.model import interp_scalar

    rng = np.random.default_rng(3)
    for alpha in np.concatenate([rng.uniform(-2.0, 2.0, 500), airframe.alpha_table_rad, [-3.0, 3.0]]):
        lift, drag = airframe.lift_drag_n(float(alpha), 12.0)
        qs = 0.5 * 1.225 * 144.0 * airframe.wing_area_m2
        cl = float(airframe.cl_static(alpha))
        assert lift == pytest.approx(qs * cl, rel=1e-12, abs=1e-12)
        assert drag == pytest.approx(qs * float(airframe.cd(alpha, cl)), rel=1e-12)
        assert interp_scalar(float(alpha), (0.0, 1.0), (2.0, 4.0)) == pytest.approx(np.interp(alpha, [0, 1], [2, 4]))
    assert math.isnan(interp_scalar(math.nan, (0.0, 1.0), (2.0, 4.0)))


def test_interp_pair_is_two_interp_scalars_with_one_search(airframe):
    import numpy as np

    from fwjsb.airframe.model import interp_pair, interp_scalar

    xs, ys, zs = airframe._alpha_tuple, airframe._cl_tuple, airframe._cd_sep_tuple
    rng = np.random.default_rng(4)
    for x in [*rng.uniform(-2.0, 2.0, 500), *xs, -3.0, 3.0]:
        assert interp_pair(float(x), xs, ys, zs) == (interp_scalar(x, xs, ys), interp_scalar(x, xs, zs))
    assert all(math.isnan(v) for v in interp_pair(math.nan, xs, ys, zs))


def _copied_aircraft(tmp_path, edit):
    import shutil

    from fwjsb.core.resources import AIRCRAFT_DIR

    folder = tmp_path / "aircraft" / "copy"
    shutil.copytree(AIRCRAFT_DIR / "uav3kg", folder)
    xml = folder / "copy.xml"
    (folder / "uav3kg.xml").rename(xml)
    xml.write_text(edit(xml.read_text()))
    return xml


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace("<x> 0.05 </x> <y> 0 </y> <z> -0.15 </z>", "<x> nan </x> <y> 0 </y> <z> -0.15 </z>", 1),
     "not a finite point"),
    (lambda t: t.replace('<point name="TAIL"> <location unit="M">', '<point name="TAIL"> <location unit="DEG">'),
     "'DEG' is not a length"),
    (lambda t: t.replace('<location name="CG" unit="M">', '<location name="CG" unit="KG">'), "'KG' is not a length"),
], ids=["nan", "angle unit", "mass unit on the CG"])
def test_a_hull_point_or_cg_that_is_not_a_finite_length_is_one_clear_input_error(tmp_path, edit, message):
    """Issue 27: the hull is what ground contact is judged on; a point it cannot place is refused, naming the file."""
    xml = _copied_aircraft(tmp_path, edit)
    with pytest.raises(InputError, match=message) as e:
        load_airframe(str(xml))
    assert "\n" not in str(e.value) and "copy.xml" in str(e.value)


OWN_EXTERNAL_REACTIONS = """<external_reactions>
    <force name="other" frame="BODY">
      <function><value> 0 </value></function>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>

  """


@pytest.mark.parametrize("edit", [
    lambda t: t.replace('<location name="CG" unit="M"> <x> 0.30 </x>',
                        '<location unit="IN" name="CG"> <x> 11.811 </x>'),
    lambda t: t.replace('<axis name="DRAG">', '<axis name="DRAG" unit="LBS">'),
    lambda t: t.replace("<propulsion>", OWN_EXTERNAL_REACTIONS + "<propulsion>"),
], ids=["CG in inches, attributes swapped", "DRAG axis with a unit", "its own external reactions"])
def test_the_uncertainty_machinery_fits_other_valid_spellings_of_the_file(tmp_path, edit):
    """An uncertain airplane's copy loads in JSBSim with every entry, however the file spells what it reads."""
    import jsbsim

    from fwjsb.airframe.properties import CATALOGUE
    from fwjsb.airframe.variants import variant_xml

    copy = variant_xml(_copied_aircraft(tmp_path, edit), uncertainty=True)
    fdm = jsbsim.FGFDMExec(str(copy.parent.parent.parent), None)
    fdm.set_aircraft_path(copy.parent.parent.name)
    assert fdm.load_model(copy.stem)
    pm = fdm.get_property_manager()
    assert all(pm.get_node(p.name) is not None for p in CATALOGUE if p.uncertainty)


def test_an_uncertain_airplane_whose_file_lacks_what_the_machinery_needs_is_one_line():
    from fwjsb.airframe.uncertainty_xml import add_uncertainty_machinery

    text = (AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml").read_text()
    no_drag = text.replace('<axis name="DRAG">', '<axis name="SIDEWAYS">', 1)
    with pytest.raises(InputError, match="uncertainty: x.xml has no DRAG axis") as e:
        add_uncertainty_machinery(no_drag, "x.xml")
    assert "\n" not in str(e.value)
