"""The airframe uncertainty's machinery (docs/aircraft.md, "Uncertainty for sweeps"), written into a copy of an
aircraft XML only when a flight's airplane differs from the nominal one.

The shipped XML is the nominal airplane and carries none of it: at the nominal factors every entry adds exactly 0
(a point mass of weight 0, forces of (1 - 1) x ..., a throttle position of 1 x the command), and JSBSim would still
evaluate them at every step (~7 % of a run(), issue 27). `add_uncertainty_machinery` puts into the text of an
aircraft file:

- mass: a point mass at the CG (its weight, inertia/pointmass-weight-lbs, is set to (mass_scale - 1) x the empty
  weight). At the CG it moves neither the CG nor the inertias: its location is copied from the file's CG.
- lift, drag, pitch: a last function on the LIFT, DRAG and PITCH axes adding (lift-scale - 1) x the lift,
  (drag-scale - 1) x the sum of the axis's drag functions and cm-offset qbar S cbar.
- propeller efficiency: an external force (propeller-efficiency - 1) x the propeller's thrust at the thruster and
  along its axis, so that the airplane is pushed by propeller-efficiency x the thrust of the rotor's state while the
  rotor's torque, speed and current are unchanged; propulsion/engine/thrust-lbs stays the propeller model's thrust
  (what the thrust loop and ReducedState.thrust_n read: the nominal model's estimate from the rotor's state).
- motor efficiency: a system after every throttle writer (fwjsb's loops in Python or the inner-loops system) and
  before the servos: the motor sees motor-efficiency x the command.

The entries are placed where the hand-written file carried them before issue 27, in the same order, so an uncertain
flight flies the same series bit for bit (tests/test_uncertainty.py).
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

from fwjsb.airframe import properties as P
from fwjsb.core.errors import InputError

NAMES = {  # the properties the fragments below name, spelt by the catalogue (fwjsb/airframe/properties.py)
    "lift_scale": P.UNC_LIFT_SCALE, "drag_scale": P.UNC_DRAG_SCALE, "cm_offset": P.UNC_CM_OFFSET,
    "propeller_efficiency": P.UNC_PROPELLER_EFFICIENCY, "motor_efficiency": P.UNC_MOTOR_EFFICIENCY,
    "lift_unc": P.UNC_LIFT, "drag_unc": P.UNC_DRAG, "pitch_unc": P.UNC_PITCH, "lift": P.LIFT_FORCE,
    "thrust": P.THRUST, "throttle_cmd": P.THROTTLE_CMD, "throttle_pos": P.THROTTLE_POS}

_POINT_MASS = """    <pointmass name="fwjsb uncertainty: mass">
      <weight unit="LBS"> 0 </weight>
      {cg_location}
    </pointmass>
"""

_PROPELLER_FORCE = """<external_reactions>
    <property value="1"> {propeller_efficiency} </property>
    <force name="fwjsb-propeller-efficiency" frame="BODY">
      <function>
        <product>
          <difference> <property> {propeller_efficiency} </property> <value> 1 </value> </difference>
          <property> {thrust} </property>
        </product>
      </function>
      {thruster_location}
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>

  """

_MOTOR_SYSTEM = """<system name="fwjsb uncertainty">
    <property value="1"> {motor_efficiency} </property>
    <channel name="fwjsb uncertainty: motor">
      <fcs_function name="fwjsb/uncertainty/throttle-seen">
        <function><product>
          <property> {motor_efficiency} </property> <property> {throttle_cmd} </property>
        </product></function>
        <output> {throttle_pos} </output>
      </fcs_function>
    </channel>
  </system>

  """

_AERO_PROPERTIES = """
    <property value="1"> {lift_scale} </property>
    <property value="1"> {drag_scale} </property>
    <property value="0"> {cm_offset} </property>"""

_LIFT = """      <function name="{lift_unc}">
        <description>Airframe uncertainty: (lift-scale - 1) x the lift above</description>
        <product>
          <difference> <property> {lift_scale} </property> <value> 1 </value> </difference>
          <property> {lift} </property>
        </product>
      </function>
"""

_DRAG = """      <function name="{drag_unc}">
        <description>Airframe uncertainty: (drag-scale - 1) x the sum of the drag functions above</description>
        <product>
          <difference> <property> {drag_scale} </property> <value> 1 </value> </difference>
          <sum>
{drag_terms}
          </sum>
        </product>
      </function>
"""

_PITCH = """      <function name="{pitch_unc}">
        <description>Airframe uncertainty: a pitching-moment coefficient offset, cm-offset</description>
        <product>
          <property> aero/qbar-area </property> <property> metrics/cbarw-ft </property>
          <property> {cm_offset} </property>
        </product>
      </function>
"""


def _once(pattern: str, text: str, where: str, what: str) -> re.Match:
    found = list(re.finditer(pattern, text, re.S))
    if len(found) != 1:
        raise InputError("uncertainty", f"{where} has {len(found) or 'no'} {what}: an uncertain airplane needs one "
                         "(fwjsb/airframe/uncertainty_xml.py)")
    return found[0]


@lru_cache(maxsize=32)
def check_fits(xml: Path) -> None:
    """Raise the InputError add_uncertainty_machinery would for the file `xml`, once per file and process (a sweep
    validates every flight's scenario)."""
    add_uncertainty_machinery(xml.read_text(), str(xml))


def add_uncertainty_machinery(text: str, where: str = "aircraft XML") -> str:
    """The aircraft XML `text` with the uncertainty's entries added (see the module's doc)."""
    if P.UNC_LIFT_SCALE.name in text:
        raise InputError("uncertainty", f"{where} already carries the uncertainty machinery")
    cg = _once(r'<location\b[^>]*\bname="CG"[^>]*>.*?</location>', text, where, "mass_balance CG location").group(0)
    cg_location = re.sub(r'\s+name="CG"', "", cg, count=1)
    thruster = _once(r"<thruster\b.*?</thruster>", text, where, "thruster").group(0)
    thruster_location = _once(r"<location\b.*?</location>", thruster, where, "thruster location").group(0)

    def before_axis_end(text: str, axis: str, block: str) -> str:
        m = _once(rf'<axis\b[^>]*\bname="{axis}"[^>]*>.*?\n( *</axis>)', text, where, f"{axis} axis")
        return text[:m.start(1)] + block + text[m.start(1):]

    drag_axis = _once(r'<axis\b[^>]*\bname="DRAG"[^>]*>(.*?)</axis>', text, where, "DRAG axis").group(1)
    drag_terms = "\n".join(f"            <property> {name} </property>"
                           for name in re.findall(r'<function name="([^"]+)"', drag_axis))
    names = {key: prop.name for key, prop in NAMES.items()}
    text = before_axis_end(text, "LIFT", _LIFT.format(**names))
    text = before_axis_end(text, "DRAG", _DRAG.format(drag_terms=drag_terms, **names))
    text = before_axis_end(text, "PITCH", _PITCH.format(**names))
    m = _once(r"<aerodynamics>", text, where, "aerodynamics")
    text = text[:m.end()] + _AERO_PROPERTIES.format(**names) + text[m.end():]
    m = _once(r"<flight_control\b", text, where, "flight_control")
    text = text[:m.start()] + _MOTOR_SYSTEM.format(**names) + text[m.start():]
    force = _PROPELLER_FORCE.format(thruster_location=thruster_location, **names)
    if "<external_reactions" in text:  # the file's own: the force joins them (JSBSim reads one such element)
        m = _once(r"\n( *)</external_reactions>", text, where, "</external_reactions>")
        inner = force[force.index("\n") + 1:force.rindex("  </external_reactions>")]
        text = text[:m.start() + 1] + inner + text[m.start() + 1:]
    else:
        m = _once(r"<propulsion>", text, where, "propulsion")
        text = text[:m.start()] + force + text[m.start():]
    m = _once(r"\n( *</mass_balance>)", text, where, "mass_balance")
    return text[:m.start(1)] + _POINT_MASS.format(cg_location=cg_location) + text[m.start(1):]
