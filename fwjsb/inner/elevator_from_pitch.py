"""Elevator from pitch: either track theta_d (PID) or realise the paper's pitch torque tau.

`theta` mode: the autopilot way, a PD on the pitch error with an integral, scheduled on qbar; it needs
theta_d and q_d only (eq. alpha_comand gives theta_d = alpha_d + gamma_d).

`tau` mode: the paper's way. Eq. model_longitudinal has I_y q_dot = tau, with tau the whole pitching
moment. The airplane's moment is qbar S c (Cm0 + Cm_alpha alpha + Cm_q c q / (2V) + Cm_de de), so the
elevator that makes the moment equal tau is the inversion
    de = (tau / (qbar S c) - Cm0 - Cm_alpha alpha - Cm_q c q / (2V)) / Cm_de,
with the coefficients read from the aircraft XML (fwjsb.airframe.model).
"""

from __future__ import annotations

from fwjsb.airframe.model import Airframe
from fwjsb.inner.pi import Integrator, clip


class ElevatorFromPitch:
    __slots__ = ("k_theta", "k_q", "integral", "qbar_ref")

    def __init__(self, dt: float, qbar_ref_pa: float, k_theta: float = 2.0, k_q: float = 0.6,
                 k_i: float = 1.0, integral_limit: float = 0.3):
        self.k_theta = k_theta  # elevator (normalised) per rad of pitch error
        self.k_q = k_q  # per rad/s of pitch-rate error
        self.integral = Integrator(k_i, integral_limit, dt)
        self.qbar_ref = qbar_ref_pa

    def reset(self, trim: float = 0.0) -> None:
        self.integral.reset(trim)

    def update(self, theta_d_rad: float, theta_rad: float, q_d_rad_s: float, q_rad_s: float,
               qbar_pa: float) -> float:
        """Normalised elevator command (+ = nose down) in [-1, 1]."""
        err = theta_d_rad - theta_rad
        schedule = self.qbar_ref / max(qbar_pa, 0.25 * self.qbar_ref)
        cmd = -schedule * (self.k_theta * err + self.k_q * (q_d_rad_s - q_rad_s) + self.integral.update(err))
        return clip(cmd, -1.0, 1.0)


class ElevatorFromTorque:
    """The paper's tau realised by inverting the airframe's pitching-moment model."""

    __slots__ = ("cm0", "cm_alpha", "cm_q", "cm_de", "sc", "half_c", "de_max")

    def __init__(self, airframe: Airframe):
        self.cm0, self.cm_alpha = airframe.cm0, airframe.cm_alpha
        self.cm_q, self.cm_de = airframe.cm_q, airframe.cm_de
        self.sc = airframe.wing_area_m2 * airframe.chord_m
        self.half_c = 0.5 * airframe.chord_m
        self.de_max = airframe.elevator_max_rad

    def update(self, tau_n_m: float, alpha_rad: float, q_rad_s: float, v_mps: float, qbar_pa: float) -> float:
        cm_needed = tau_n_m / (max(qbar_pa, 1.0) * self.sc)
        cm_rest = self.cm0 + self.cm_alpha * alpha_rad + self.cm_q * self.half_c / max(v_mps, 1.0) * q_rad_s
        de_rad = (cm_needed - cm_rest) / self.cm_de
        return clip(de_rad / self.de_max, -1.0, 1.0)
