"""Bank from yaw rate: the coordinated turn.

A level coordinated turn at airspeed V and turn rate omega needs the bank phi = atan(V omega / g)
(lift tilted so that its horizontal part is the centripetal force m V omega). The paper's omega
(eq. control_omega) becomes a bank command this way, bounded by the bank limit.
"""

from __future__ import annotations

import math

from fwjsb.airframe.model import G0


def bank_from_yaw_rate(omega_rad_s: float, v_mps: float, bank_limit_rad: float, g: float = G0) -> float:
    phi = math.atan(v_mps * omega_rad_s / g)
    return bank_limit_rad if phi > bank_limit_rad else (-bank_limit_rad if phi < -bank_limit_rad else phi)


def yaw_rate_from_bank(phi_rad: float, v_mps: float, g: float = G0) -> float:
    """The inverse: the turn rate a coordinated turn at bank phi gives."""
    return g * math.tan(phi_rad) / max(v_mps, 1e-3)
