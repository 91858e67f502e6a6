"""Rudder from sideslip: turn coordination (beta -> 0) and a yaw damper.

The rudder pushes the nose into the relative wind (beta > 0, wind from the right, needs nose right, a
negative rudder in this airframe's convention) and damps the yaw rate about the steady-turn value
r_turn = (g / V) sin(phi) cos(theta), so that it does not fight a coordinated turn. A roll-rate term
(an aileron-rudder interconnect) cancels the adverse yaw of rolling (Cn_p < 0, Cn_da < 0).
"""

from __future__ import annotations

from fwjsb.inner.pi import Integrator, clip


class RudderFromSideslip:
    __slots__ = ("k_beta", "k_r", "k_p", "integral", "qbar_ref")

    def __init__(self, dt: float, qbar_ref_pa: float, k_beta: float = 6.0, k_r: float = 4.0,
                 k_p: float = 0.4, k_i: float = 2.0, integral_limit: float = 0.3):
        self.k_beta = k_beta  # rudder (normalised) per rad of sideslip
        self.k_r = k_r  # per rad/s of yaw-rate excess
        self.k_p = k_p  # per rad/s of roll rate
        self.integral = Integrator(k_i, integral_limit, dt)
        self.qbar_ref = qbar_ref_pa

    def reset(self, trim: float = 0.0) -> None:
        self.integral.reset(trim)

    def update(self, beta_rad: float, r_rad_s: float, r_turn_rad_s: float, p_rad_s: float,
               qbar_pa: float) -> float:
        """Normalised rudder command (+ = nose left) in [-1, 1]."""
        schedule = self.qbar_ref / max(qbar_pa, 0.25 * self.qbar_ref)
        cmd = schedule * (-self.k_beta * beta_rad + self.k_r * (r_rad_s - r_turn_rad_s)
                          - self.k_p * p_rad_s - self.integral.update(beta_rad))
        return clip(cmd, -1.0, 1.0)
