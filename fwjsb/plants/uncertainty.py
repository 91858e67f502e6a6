"""How the flown airplane differs from its nominal model: the scenario's `uncertainty:` block as plant numbers.

The law and the inner loops are built on the nominal airframe (fwjsb.airframe.model's parse of the aircraft XML); the
plant flies these factors as the truth. On JSBSim an uncertain airplane flies a copy of the aircraft XML that carries
the entries these factors set (fwjsb/airframe/uncertainty_xml.py; docs/aircraft.md, "Uncertainty for sweeps"); the
nominal one flies the file as shipped, without them. The point-mass plant applies the three it has (mass, lift,
drag). The defaults are the nominal airplane, bit for bit: at them every factor multiplies by exactly 1 or adds
exactly 0.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AirframeUncertainty:
    mass_scale: float = 1.0  # true mass / nominal (a point mass at the CG: the inertias stay nominal)
    lift_scale: float = 1.0  # true lift / nominal, at every state
    drag_scale: float = 1.0  # true drag / nominal, at every state
    cm_offset: float = 0.0  # pitching-moment coefficient added (+ nose up), on qbar S cbar
    propeller_efficiency: float = 1.0  # thrust / nominal at the same rotor state (its torque and current unchanged)
    motor_efficiency: float = 1.0  # the fraction of the commanded voltage the motor sees

    @property
    def nominal(self) -> bool:
        return self == NOMINAL


NOMINAL = AirframeUncertainty()
