"""Aileron from bank: PI on the bank error with roll-rate damping, scheduled on dynamic pressure.

Roll acceleration per aileron grows with qbar, so the gains are divided by qbar / qbar_ref to keep the
loop's bandwidth the same across the speed range. The integral absorbs the propeller's torque.
"""

from __future__ import annotations

from fwjsb.inner.pi import Integrator, clip


class AileronFromBank:
    __slots__ = ("k_phi", "k_p", "integral", "qbar_ref")

    def __init__(self, dt: float, qbar_ref_pa: float, k_phi: float = 2.5, k_p: float = 0.05,
                 k_i: float = 0.5, integral_limit: float = 0.3, integral_band_rad: float = 0.1):
        self.k_phi = k_phi  # aileron (normalised) per rad of bank error
        self.k_p = k_p  # per rad/s of roll rate
        self.integral = Integrator(k_i, integral_limit, dt, integral_band_rad)
        self.qbar_ref = qbar_ref_pa

    def reset(self, trim: float = 0.0) -> None:
        self.integral.reset(trim)

    def update(self, phi_cmd_rad: float, phi_rad: float, p_rad_s: float, qbar_pa: float) -> float:
        """Normalised aileron command (+ = roll right) in [-1, 1]."""
        err = phi_cmd_rad - phi_rad
        schedule = self.qbar_ref / max(qbar_pa, 0.25 * self.qbar_ref)
        cmd = schedule * (self.k_phi * err - self.k_p * p_rad_s + self.integral.update(err))
        return clip(cmd, -1.0, 1.0)
