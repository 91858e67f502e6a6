"""The records that cross between plant and controller, in SI.

Frames: a local NED frame at the scenario's origin, with x north (m), y east (m) and h the altitude
above the origin's ground, up (m). Angles are in rad; heading psi and course are measured from north,
clockwise (so a circle flown clockwise seen from above has psi increasing). This is the paper's frame
for eq. model_lateral: x_dot = v cos(psi), y_dot = v sin(psi).
"""

from __future__ import annotations

from typing import NamedTuple

NAN = float("nan")

# Both records are NamedTuples: immutable, named, and ~5x cheaper to build than frozen dataclasses. They are
# built at every guidance step.


class ReducedState(NamedTuple):
    """The paper's reduced state (v, gamma, theta, q, alpha, x, y, psi) plus what a 6-DOF airplane adds.

    On the point-mass plant phi, beta, p, r are 0, course = psi and ground speed = v (no wind there).
    """

    t_s: float
    v_mps: float  # airspeed
    gamma_rad: float  # flight-path angle (the paper's gamma; it calls it "bank" by a typo)
    theta_rad: float  # pitch
    q_rad_s: float  # pitch rate
    alpha_rad: float  # angle of attack
    x_m: float  # north
    y_m: float  # east
    h_m: float  # altitude, up
    psi_rad: float  # heading
    course_rad: float  # course over ground
    ground_speed_mps: float  # horizontal ground speed
    phi_rad: float = 0.0  # bank
    beta_rad: float = 0.0  # sideslip
    p_rad_s: float = 0.0  # roll rate
    r_rad_s: float = 0.0  # yaw rate
    thrust_n: float = 0.0  # measured thrust
    accel_x_mps2: float = 0.0  # specific force along body x (what an accelerometer reads; g sin(theta) when steady)


class Command(NamedTuple):
    """What a law asks of the plant: one record for both families of laws.

    The paper's family (fwjsb/control/flores.py) sets thrust_n, the propulsive force T (eq. T_control);
    theta_d_rad / q_d_rad_s, the pitch the longitudinal law wants (eq. alpha_comand: theta_d = alpha_d + gamma_d);
    tau_n_m, the paper's pitch torque (eq. control_tau, with the feed-forward I_y q_d_dot); and omega_rad_s, the
    yaw-rate command (eq. control_omega). The point-mass plant applies thrust, tau and omega directly; the JSBSim
    plant turns them into throttle, elevator, aileron and rudder through its inner loops.

    An autopilot's family (L1 or NPFG with TECS) sets throttle (0..1, straight to the motor), theta_d_rad (and
    q_d_rad_s) for the same pitch loop, and bank_rad for the same roll loop; its thrust_n, tau_n_m and omega_rad_s
    are NaN. The attitude loops, the limits and the airframe are the same for both: a comparison is of guidance and
    energy control only.
    """

    thrust_n: float
    theta_d_rad: float
    tau_n_m: float
    omega_rad_s: float
    q_d_rad_s: float = 0.0
    turn_speed_mps: float | None = None  # the speed omega turns (ground speed when omega is a course rate);
    # None: the airspeed. The coordinated-turn bank is atan(turn_speed omega / g).
    throttle: float | None = None  # set: the motor gets this throttle (no thrust loop)
    bank_rad: float | None = None  # set: the roll loop gets this bank (instead of the bank omega needs)

    @classmethod
    def paper(cls, thrust_n: float, theta_d_rad: float, tau_n_m: float, omega_rad_s: float, q_d_rad_s: float = 0.0,
              turn_speed_mps: float | None = None) -> Command:
        """The paper's family: thrust, pitch (the pitch loop tracks theta_d and q_d; tau for elevator: tau), yaw
        rate."""
        return cls(thrust_n, theta_d_rad, tau_n_m, omega_rad_s, q_d_rad_s, turn_speed_mps)

    @classmethod
    def attitude(cls, throttle: float, theta_d_rad: float, bank_rad: float, q_d_rad_s: float = 0.0) -> Command:
        """An autopilot's family: throttle (0..1, straight to the motor), pitch and bank for the attitude loops."""
        return cls(NAN, theta_d_rad, NAN, NAN, q_d_rad_s, None, throttle, bank_rad)


