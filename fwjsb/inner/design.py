"""Inner-loop gains from the airframe: its inertias, control derivatives and natural dynamics.

Each attitude loop is designed on the second-order model of its axis at the reference dynamic pressure qbar_ref
(the loops divide their gains by qbar / qbar_ref, so the design holds across the speed range), by placing the
closed loop's natural frequency and damping (successive loop closure, as in Beard and McLain, Small Unmanned
Aircraft, ch. 6):

- Roll (aileron from bank): p' = L_p p + L_a a, with L_a = qbar S b C_l_da a_max / I_x (per unit of normalised
  aileron) and L_p = qbar S b C_l_p (b / 2V) / I_x. With a = k_phi (phi_c - phi) - k_p p the loop is
  phi'' + (k_p L_a - L_p) phi' + k_phi L_a phi = k_phi L_a phi_c, so
  k_phi = w^2 / L_a and k_p = (2 zeta w + L_p) / L_a, with w = ROLL_FREQUENCY_RAD_S: the bank response is a fixed
  specification, the one the guidance's heading law is tuned against; the airframe (I_x, C_l_da, C_l_p) sets the
  gains that deliver it. (Making w a fixed fraction of the roll-subsidence rate |L_p| instead was tried: on the
  realistic airframe it gave a slower bank loop and up to 50 % more cross-track error in turbulence.)
- Pitch (elevator from pitch): theta'' = -a1 theta' - a2 theta + a3 e with a1 = qbar S c |C_m_q| (c / 2V) / I_y,
  a2 = qbar S c |C_m_alpha| / I_y (the pitch stiffness; sqrt(a2) is the short period's undamped frequency in this
  model) and a3 = qbar S c |C_m_de| e_max / I_y. With e = k_theta (theta_d - theta) + k_q (q_d - q):
  w^2 = a2 + k_theta a3 and 2 zeta w = a1 + k_q a3, with w = PITCH_FREQUENCY_RATIO sqrt(a2): the pitch loop must
  stay faster than the airframe's own pitch stiffness (a fixed w below sqrt(a2) would need k_theta < 0), so its
  frequency is set relative to it.
- Yaw (rudder from sideslip): the hand-tuned gains (RUDDER_GAINS below, with the reason).

The ratios and dampings are what the hand-tuned gains fwjsb flew before this design (k_phi 2.5, k_p 0.05,
k_theta 2.0, k_q 0.6) gave on the airframe they were tuned on (I_x 0.25, I_y 1.0, I_z 1.2, the paper_inertia
variant): roll w 7.98 rad/s, zeta 1.26; pitch w 5.38 rad/s = 1.41 sqrt(a2), zeta 0.64. On that airframe the
design gives back those gains to within the rounding of the ratios; on another airframe, or over a sweep of its
uncertainty, it keeps the same closed-loop character instead of the same numbers. Integral gains keep their ratio
to the proportional gain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwjsb.airframe.model import RHO_SL, Airframe

ROLL_FREQUENCY_RAD_S = 7.98  # closed-loop bank natural frequency: what the guidance's heading law is tuned against
ROLL_DAMPING = 1.26
PITCH_FREQUENCY_RATIO = 1.41  # closed-loop pitch natural frequency / sqrt(pitch stiffness a2)
PITCH_DAMPING = 0.64
AILERON_KI_RATIO = 0.2  # k_i / k_phi, as hand-tuned
ELEVATOR_KI_RATIO = 0.5  # k_i / k_theta, as hand-tuned
# Not derived: scaling the hand-tuned rudder gains by I_z / 1.2 (the same closed loop as on the airframe they were
# tuned on) was measured worse on the realistic airframe: sideslip in a 30 deg bank entry 2.2 deg instead of 1.0.
RUDDER_GAINS = {"k_beta": 6.0, "k_r": 4.0, "k_p": 0.4, "k_i": 2.0}


@dataclass(frozen=True)
class AxisModel:
    """The second-order model of one axis and the closed loop the design puts on it."""

    frequency_rad_s: float
    damping: float
    control_power: float  # angular acceleration per unit of normalised surface, rad/s^2
    stiffness: float  # rad/s^2 per rad (pitch: a2; roll: 0)
    rate_damping: float  # 1/s (pitch: a1; roll: -L_p)

    @property
    def settling_time_s(self) -> float:
        """2 % settling time of the closed loop's slowest pole."""
        w, z = self.frequency_rad_s, self.damping
        slowest = z * w if z <= 1.0 else w * (z - math.sqrt(z * z - 1.0))
        return 4.0 / slowest


@dataclass(frozen=True)
class InnerLoopGains:
    aileron: dict
    elevator: dict
    rudder: dict
    roll: AxisModel
    pitch: AxisModel


def roll_frequency_rad_s(time_constant_s: float | None) -> float:
    """The bank loop's natural frequency for a first-order time constant tau = 2 zeta / w (the sum of the second
    order's two time constants; ROLL_DAMPING kept): None is fwjsb's own, ROLL_FREQUENCY_RAD_S (tau 0.316 s). An
    autopilot's roll time constant (ArduPlane's RLL2SRV_TCONST, PX4's FW_R_TC) is the first-order response its
    roll controller is designed for: the desired roll rate is the bank error over it."""
    return ROLL_FREQUENCY_RAD_S if time_constant_s is None else 2.0 * ROLL_DAMPING / time_constant_s


def design(airframe: Airframe, qbar_ref_pa: float, roll_time_constant_s: float | None = None) -> InnerLoopGains:
    af = airframe
    v = math.sqrt(2.0 * qbar_ref_pa / RHO_SL)
    qs = qbar_ref_pa * af.wing_area_m2
    l_a = qs * af.span_m * abs(af.cl_da) * af.aileron_max_rad / af.ixx_kg_m2
    l_p = qs * af.span_m * af.cl_p * (af.span_m / (2.0 * v)) / af.ixx_kg_m2  # < 0
    w_roll = roll_frequency_rad_s(roll_time_constant_s)
    k_phi = w_roll * w_roll / l_a
    k_p = max(0.0, (2.0 * ROLL_DAMPING * w_roll + l_p) / l_a)
    a1 = qs * af.chord_m * abs(af.cm_q) * (af.chord_m / (2.0 * v)) / af.iyy_kg_m2
    a2 = qs * af.chord_m * abs(af.cm_alpha) / af.iyy_kg_m2
    a3 = qs * af.chord_m * abs(af.cm_de) * af.elevator_max_rad / af.iyy_kg_m2
    w_pitch = PITCH_FREQUENCY_RATIO * math.sqrt(a2)
    k_theta = (w_pitch * w_pitch - a2) / a3
    k_q = max(0.0, (2.0 * PITCH_DAMPING * w_pitch - a1) / a3)
    return InnerLoopGains(
        aileron={"k_phi": k_phi, "k_p": k_p, "k_i": AILERON_KI_RATIO * k_phi},
        elevator={"k_theta": k_theta, "k_q": k_q, "k_i": ELEVATOR_KI_RATIO * k_theta},
        rudder=dict(RUDDER_GAINS),
        roll=AxisModel(w_roll, (k_p * l_a - l_p) / (2.0 * w_roll), l_a, 0.0, -l_p),
        pitch=AxisModel(w_pitch, (a1 + k_q * a3) / (2.0 * w_pitch), a3, a2, a1),
    )


@dataclass(frozen=True)
class SteadyRateSurfaces:
    """The normalised surface a steady body rate needs at a dynamic pressure: what ArduPilot's AUTOTUNE measures as a
    rate loop's feed-forward (AP_AutoTune::update: the actuator over the achieved rate, in steady rate), and what a
    PX4 user sets FW_RR_FF / FW_PR_FF to (the FW rate controller tuning guide: the feed-forward alone flies the
    demanded rate)."""

    aileron_per_rad_s: float  # roll right per rad/s of roll rate, normalised aileron
    elevator_per_rad_s: float  # nose up per rad/s of pitch rate, normalised elevator (fwjsb's + is nose down)


def steady_rate_surfaces(airframe: Airframe, qbar_ref_pa: float) -> SteadyRateSurfaces:
    """From the axis models above, at qbar_ref (sea-level density: V is the equivalent airspeed):
    - roll: the roll subsidence p' = L_p p + L_a a settles at p = L_a a / |L_p|, so a = |L_p| / L_a per rad/s,
      = |C_l_p| b / (2 V C_l_da a_max);
    - pitch: a steady pull-up at rate q needs the extra lift m V q, from alpha and from the rate itself:
      qbar S (C_L_alpha d_alpha + C_L_q c q / 2V) = m V q; the moment stays balanced:
      C_m_alpha d_alpha + C_m_q c q / 2V + C_m_de d_e = 0, so d_e per q = (|C_m_alpha| d_alpha / q + |C_m_q| c / 2V)
      / |C_m_de| (normalised by e_max)."""
    af = airframe
    v = math.sqrt(2.0 * qbar_ref_pa / RHO_SL)
    aileron = abs(af.cl_p) * af.span_m / (2.0 * v) / (abs(af.cl_da) * af.aileron_max_rad)
    half_c_over_v = af.chord_m / (2.0 * v)
    alpha_per_q = (af.mass_kg * v - qbar_ref_pa * af.wing_area_m2 * af.cl_q * half_c_over_v) / (
        qbar_ref_pa * af.wing_area_m2 * af.cl_alpha_per_rad)
    elevator = (abs(af.cm_alpha) * alpha_per_q + abs(af.cm_q) * half_c_over_v) / (abs(af.cm_de) * af.elevator_max_rad)
    return SteadyRateSurfaces(aileron, elevator)
