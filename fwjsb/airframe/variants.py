"""Variants of a shipped airplane, made at run time: the same aircraft files with other inertias.

The shipped XML is the airplane (plain JSBSim loads it as it is, and trims it). A variant is a copy of its folder,
written once per process into a temporary directory, where only numbers of the <mass_balance> inertia or the
propeller's rotor inertia differ, or that carries the airframe uncertainty's machinery. Four uses:

- `paper_inertia`: the paper's I_y = 1.0 kg m^2 (Sec. IV) with the I_x and I_z fwjsb shipped with it before it had
  a build-up (0.25 and 1.2): for like-for-like comparisons with the point-mass model, whose I_y the paper fixes.
- the physical rotor: the propeller file's <ixx> is the rotor JSBSim's trim converges on (TRIM_ROTOR_IXX), so that
  plain JSBSim and FlightGear trim the airplane; its <physical_ixx> is the rotor fwjsb flies, in a copy whose <ixx>
  is that value (plants/jsbsim/plant.py).
- the trim twin, for an aircraft whose <ixx> is lighter than TRIM_ROTOR_IXX: the same airplane with a rotor of
  TRIM_ROTOR_IXX. JSBSim's trim does not converge on a light electric rotor (its engine steady-state search
  marches in explicit 0.5 s steps and diverges); a steady state does not depend on the rotor's inertia, so the
  twin's trim is the airplane's trim. The shipped uav3kg is its own twin.
- an uncertain airplane (the scenario's `uncertainty:` off its defaults): the same file with the entries that scale
  its lift, drag, pitching moment, mass, propeller and motor (fwjsb/airframe/uncertainty_xml.py), which the nominal
  file does not carry because there each would add exactly 0 at every step.
"""

from __future__ import annotations

import atexit
import hashlib
import re
import shutil
import tempfile
from pathlib import Path

from fwjsb.airframe.uncertainty_xml import add_uncertainty_machinery

INERTIA_VARIANTS: dict[str, dict[str, float] | None] = {
    "realistic": None,  # the shipped XML: the build-up of docs/aircraft.md
    "paper_inertia": {"ixx": 0.25, "iyy": 1.0, "izz": 1.2, "ixz": 0.0},
}
TRIM_ROTOR_IXX = 1.0e-3  # kg m^2: JSBSim's trim converges from 9 to 20 m/s with this rotor (docs/aircraft.md)

_made: dict[tuple, Path] = {}
_root: Path | None = None


def _scratch() -> Path:
    global _root
    if _root is None:
        _root = Path(tempfile.mkdtemp(prefix="fwjsb-variants-"))
        atexit.register(shutil.rmtree, _root, True)
    return _root


def set_xml_number(text: str, tag: str, value: str, where: str) -> str:
    """The XML `text` with the number of its first <tag> replaced by `value` (already formatted), attributes and
    everything else kept as written."""
    pattern = re.compile(rf"(<{tag}\b[^>]*>)\s*[-+0-9.eE]+\s*(</{tag}>)")
    if not pattern.search(text):
        raise ValueError(f"{where}: no <{tag}> to set")
    return pattern.sub(lambda m: f"{m.group(1)} {value} {m.group(2)}", text, count=1)


def variant_xml(xml: Path, inertia: str = "realistic", rotor_ixx_kg_m2: float | None = None,
                uncertainty: bool = False) -> Path:
    """The aircraft XML `xml` (ROOT/aircraft/NAME/NAME.xml) with another inertia set and/or rotor inertia, and/or the
    uncertainty's machinery. The shipped file itself when nothing changes."""
    body = INERTIA_VARIANTS[inertia]
    if body is None and rotor_ixx_kg_m2 is None and not uncertainty:
        return xml
    key = (str(xml), inertia, rotor_ixx_kg_m2, uncertainty)
    if key in _made:
        return _made[key]
    name = xml.stem
    target = _scratch() / f"v{len(_made)}" / "aircraft" / name
    shutil.copytree(xml.parent, target)
    if body is not None or uncertainty:
        text = (target / xml.name).read_text()
        for tag, value in (body or {}).items():
            text = set_xml_number(text, tag, repr(value), str(xml))
        if uncertainty:
            text = add_uncertainty_machinery(text, str(xml))
        (target / xml.name).write_text(text)
    if rotor_ixx_kg_m2 is not None:
        thruster = re.search(r'<thruster\s+file="([^"]+)"', (target / xml.name).read_text())
        prop = target / "Engines" / f"{thruster.group(1)}.xml"
        prop.write_text(set_xml_number(prop.read_text(), "ixx", repr(rotor_ixx_kg_m2), str(prop)))
    _made[key] = target / xml.name
    return _made[key]


def aircraft_digest(xml: Path) -> str:
    """A digest of everything JSBSim may read for the airplane `xml`: every file of its folder, subfolders too
    (Engines/, Systems/, ...), by name and content (the trim cache's key, fwjsb/plants/jsbsim/trim_cache.py: an
    edited file is a new airplane)."""
    h = hashlib.sha256(xml.name.encode())
    for part in sorted(p for p in xml.parent.rglob("*") if p.is_file()):
        h.update(str(part.relative_to(xml.parent)).encode())
        h.update(part.read_bytes())
    return h.hexdigest()
