"""The property catalogue: every entry exists in the loaded model, and nothing else spells a property."""

import re
from pathlib import Path

import jsbsim
import pytest

from fwjsb.airframe.properties import CATALOGUE, PropertyNodes
from fwjsb.airframe.variants import variant_xml
from fwjsb.core.resources import AIRCRAFT_DIR, PACKAGE_DIR


@pytest.mark.parametrize("uncertainty", [False, True])
def test_every_catalogue_property_exists_in_the_loaded_model(uncertainty):
    """The shipped file has every entry but the uncertainty's; the uncertain airplane's copy has those too."""
    jsbsim.FGJSBBase().debug_lvl = 0
    xml = variant_xml(AIRCRAFT_DIR / "uav3kg" / "uav3kg.xml", uncertainty=uncertainty)
    fdm = jsbsim.FGFDMExec(str(xml.parent.parent.parent))
    fdm.set_aircraft_path(xml.parent.parent.name)
    assert fdm.load_model("uav3kg")
    pm = fdm.get_property_manager()
    missing = [p.name for p in CATALOGUE if pm.get_node(p.name) is None and (uncertainty or not p.uncertainty)]
    assert not missing, f"catalogue entries missing from uav3kg: {missing}"
    nodes = PropertyNodes(fdm, uncertainty=uncertainty)
    assert nodes.airspeed is not None and nodes.throttle_cmd is not None
    assert (nodes.unc_lift_scale is not None) == uncertainty


def test_no_property_strings_outside_the_catalogue():
    pattern = re.compile(r"['\"](velocities|aero|attitude|fcs|propulsion|position|atmosphere|flight-path|ic)/[a-z]")
    offenders = []
    for f in Path(PACKAGE_DIR).rglob("*.py"):
        if f.name == "properties.py":
            continue
        for i, line in enumerate(f.read_text().splitlines(), 1):
            if pattern.search(line) and ".find(" not in line:  # .find(): an XML element path, not a property
                offenders.append(f"{f.relative_to(PACKAGE_DIR)}:{i}")
    assert not offenders, f"JSBSim property strings outside plants/jsbsim/properties.py: {offenders}"
