"""ArduPlane's L1 lateral guidance (ArduPilot libraries/AP_L1_Control/AP_L1_Control.cpp), in the fwjsb frame.

Written from the source, not copied from it. `L1Guidance.waypoint` follows update_waypoint (track the line A->B),
`L1Guidance.loiter` follows update_loiter (capture a circle, then fly it), and `bank_from_lateral_accel` follows
nav_roll_cd. The equations (K = 4 zeta^2 is the L1 gain, P the period, Vg the ground speed):

    L1 = max(zeta P Vg / pi, dist_min)                        the look-ahead distance
    line:   Nu2 = angle of the ground velocity from the track, Nu1 = asin(clamp(e / L1, +-sin 45 deg)) + I,
            I += Nu1 XTRACK_I dt only while |Nu1| < 5 deg, |I| <= 0.1 rad,   Nu = Nu1 + Nu2
    a_lat = K Vg^2 sin(clamp(Nu, +-pi/2)) / L1
    circle: omega = 2 pi / P; a = dir (omega^2 e_r + 2 zeta omega v_r + v_t^2 / max(R/2, R + e_r))
            with the capture law (L1 towards the centre) used instead while outside and it turns less

Frame and signs: x north, y east (m); courses from north, clockwise; vectors are (north, east) tuples. A positive
lateral acceleration is to the right (a clockwise turn, positive bank), as in ArduPilot. Nu and the integrator
keep ArduPilot's sign (positive asks for a right turn). The cross-track error does NOT: ArduPilot's is
A_air % AB, positive LEFT of the track; `crosstrack_m` here is positive RIGHT of the track (its negative). For a
loiter it is the radial error |r| - R, positive outside, as in ArduPilot.

Left out on purpose: update_heading_hold, update_level_flight, follow_path, turn_distance, reverse flight
(_reverse), the loiter radius scaling with EAS2TAS and NAVL1_LIM_BANK (loiter_radius), the no-position
(stale data) path, the nav/target bearing reports, and ArduPilot's measured dt (we use the fixed call interval,
so neither its 0.1 s dt clip nor its integrator reset after a 1 s gap applies; nor its reset when XTRACK_I is
changed in flight, as the parameters here are frozen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

Vec = tuple[float, float]  # (north, east)

G_MPS2 = 9.80665  # ArduPilot's GRAVITY_MSS (and JSBSim's standard gravity)

MODE_LINE = 0  # tracking the line A->B
MODE_LOITER_CAPTURE = 1  # flying towards the circle with the L1 law
MODE_LOITER_CIRCLE = 2  # on (or inside) the circle: PD + centripetal law
MODE_TO_A = 3  # far behind A: flying straight at A (update_waypoint's first branch)
MODE_TO_B = 4  # more than 3 s of ground speed past B: flying back at B (its second branch)

# update_waypoint: below 0.1 m/s the ground-velocity direction is meaningless, so the heading is used
VG_MIN_WAYPOINT_MPS = 0.1
# update_loiter: the loiter's ground-speed floor is 1 m/s
VG_MIN_LOITER_MPS = 1.0
# update_waypoint: "behind a +-135 deg arc centred on A" is along / |A->aircraft| < cos(135 deg) = -0.7071
BEHIND_A_COS = math.cos(math.radians(135.0))
# update_waypoint: head back to B once past it by 3 s of ground speed
PAST_B_S = 3.0
# _prevent_indecision: only when |Nu| and the last |Nu| exceed 0.9 pi and the target is > 120 deg off the nose
INDECISION_NU_RAD = 0.9 * math.pi
INDECISION_BEARING_RAD = math.radians(120.0)


@dataclass(frozen=True)
class L1Params:
    """NAVL1_* parameters (AP_L1_Control.cpp var_info) and the fixed numbers update_waypoint uses."""

    period_s: float = 17.0  # NAVL1_PERIOD (default 17 in the current table; older releases had 20)
    damping: float = 0.75  # NAVL1_DAMPING
    xtrack_i: float = 0.02  # NAVL1_XTRACK_I, 1/s; 0 disables the integrator
    xtrack_i_max_rad: float = 0.1  # update_waypoint: integrator clamp ("AHRS_TRIM_X=0.1 will drift to about 0.08")
    xtrack_i_window_rad: float = math.radians(5.0)  # update_waypoint: integrate only while |Nu1| < 5 deg
    capture_angle_rad: float = math.radians(45.0)  # update_waypoint: sin(Nu1) clamped to +-0.7071 (45 deg)
    dist_min_m: float = 0.0  # update_waypoint's dist_min argument; ArduPlane passes none (default 0)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, float | int) or math.isnan(value):
                raise ValueError(f"{f.name}: must be a number, got {value!r}")
        if self.period_s <= 0 or self.damping <= 0:
            raise ValueError("period_s and damping: must be > 0")
        if self.xtrack_i < 0 or self.xtrack_i_max_rad < 0 or self.xtrack_i_window_rad < 0 or self.dist_min_m < 0:
            raise ValueError("xtrack_i, xtrack_i_max_rad, xtrack_i_window_rad, dist_min_m: must be >= 0")
        if not 0 < self.capture_angle_rad <= math.pi / 2:
            raise ValueError("capture_angle_rad: must be in (0, pi/2]")


class L1Output(NamedTuple):
    """One guidance step (units in the names; angles in rad)."""

    lateral_accel_mps2: float  # demanded, positive right
    nu_rad: float  # the angle fed to sin() after the +-pi/2 clamp (ArduPilot's bearing error); 0 on the circle
    l1_distance_m: float
    crosstrack_m: float  # line: positive RIGHT of A->B; loiter: |r| - R, positive outside
    integrator_rad: float  # the cross-track integrator (added to Nu1; positive pushes right)
    mode: int  # MODE_LINE, MODE_LOITER_CAPTURE, MODE_LOITER_CIRCLE, MODE_TO_A, MODE_TO_B


def _cross(a: Vec, b: Vec) -> float:
    # ArduPilot's Vector2 % (vector2.cpp): a.x b.y - a.y b.x. With x north, y east, (unit u) % v is the
    # component of v to the RIGHT of u (north % east = +1), and v % (unit u) the component to its left.
    return a[0] * b[1] - a[1] * b[0]


def _dot(a: Vec, b: Vec) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _wrap_pi(angle_rad: float) -> float:
    return math.atan2(math.sin(angle_rad), math.cos(angle_rad))


def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


class L1Guidance:
    """AP_L1_Control's waypoint and loiter guidance, with its two pieces of memory (integrator, last Nu).

    Call one of `waypoint` or `loiter` every `dt_s` seconds; both share the memory, as in ArduPilot.
    """

    def __init__(self, params: L1Params, dt_s: float):
        if not dt_s > 0:
            raise ValueError(f"dt_s: must be > 0, got {dt_s}")
        self.params = params
        self.dt_s = dt_s
        # update_waypoint / update_loiter: K_L1 = 4 zeta^2 makes the linearised loop's damping ratio zeta
        self.k_l1 = 4.0 * params.damping**2
        self.reset()

    def reset(self) -> None:
        self.integrator_rad = 0.0  # AP_L1_Control::_L1_xtrack_i
        self.last_nu_rad = 0.0  # AP_L1_Control::_last_Nu (for _prevent_indecision)

    def _l1_distance_m(self, vg_mps: float) -> float:
        # update_waypoint / update_loiter: L1 = zeta P Vg / pi makes the loop's period P at any ground speed
        return self.params.damping * self.params.period_s * vg_mps / math.pi

    def _prevent_indecision(self, nu_rad: float, bearing_to_target_rad: float, heading_rad: float) -> float:
        # AP_L1_Control::_prevent_indecision: pointing away from the target, Nu sits near +-pi and can flip sign
        # every step (turn left, turn right, ...); keep the previous choice while that lasts.
        if (abs(nu_rad) > INDECISION_NU_RAD and abs(self.last_nu_rad) > INDECISION_NU_RAD
                and abs(_wrap_pi(bearing_to_target_rad - heading_rad)) > INDECISION_BEARING_RAD
                and nu_rad * self.last_nu_rad < 0.0):
            return self.last_nu_rad
        return nu_rad

    # ----------------------------------------------------------------------------------------------
    # AP_L1_Control::update_waypoint
    # ----------------------------------------------------------------------------------------------
    def waypoint(self, pos_ne: Vec, ground_vel_ne: Vec, a_ne: Vec, b_ne: Vec,
                 heading_rad: float | None = None) -> L1Output:
        """Track the line from A to B. `heading_rad` (the nose, from north) is optional: ArduPilot uses the AHRS
        yaw for its slow-speed velocity, its 'moving forwards' check and _prevent_indecision; without it the
        course over ground stands in (the same thing in still air)."""
        p = self.params
        vel = (float(ground_vel_ne[0]), float(ground_vel_ne[1]))
        vg = math.hypot(*vel)
        course = math.atan2(vel[1], vel[0])
        heading = course if heading_rad is None else heading_rad
        moving_forwards = abs(_wrap_pi(course - heading)) < math.pi / 2
        if vg < VG_MIN_WAYPOINT_MPS or not moving_forwards:
            # a small velocity along the nose, so the law still has a direction to work with
            vg = VG_MIN_WAYPOINT_MPS
            vel = (vg * math.cos(heading), vg * math.sin(heading))

        l1 = max(self._l1_distance_m(vg), p.dist_min_m)

        ab = (b_ne[0] - a_ne[0], b_ne[1] - a_ne[1])
        ab_length = math.hypot(*ab)
        if ab_length < 1e-6:  # A == B: track towards B from here, or along the nose if already there
            ab = (b_ne[0] - pos_ne[0], b_ne[1] - pos_ne[1])
            if math.hypot(*ab) < 1e-6:
                ab = (math.cos(heading), math.sin(heading))
        norm = math.hypot(*ab)
        ab = (ab[0] / norm, ab[1] / norm)

        a_air = (pos_ne[0] - a_ne[0], pos_ne[1] - a_ne[1])  # A -> aircraft
        xtrack_left_m = _cross(a_air, ab)  # ArduPilot's _crosstrack_error: positive left of the track
        a_dist = math.hypot(*a_air)
        along = _dot(a_air, ab)

        if a_dist > l1 and along / max(a_dist, 1.0) < BEHIND_A_COS:
            # far behind A (outside the +-135 deg arc ahead of it): fly straight at A first
            to_a = (-a_air[0] / a_dist, -a_air[1] / a_dist)
            nu = math.atan2(_cross(vel, to_a), _dot(vel, to_a))
            mode = MODE_TO_A
        elif along > ab_length + vg * PAST_B_S:
            # overshot B by 3 s: fly back at B
            b_air = (pos_ne[0] - b_ne[0], pos_ne[1] - b_ne[1])
            b_dist = max(math.hypot(*b_air), 1e-9)
            to_b = (-b_air[0] / b_dist, -b_air[1] / b_dist)
            nu = math.atan2(_cross(vel, to_b), _dot(vel, to_b))
            mode = MODE_TO_B
        else:
            # Nu2: the ground velocity's angle from the track (positive when it points left of it)
            nu2 = math.atan2(_cross(vel, ab), _dot(vel, ab))
            # Nu1: the angle from the track to the L1 point; the clamp caps the capture angle at 45 deg
            sin_cap = math.sin(p.capture_angle_rad)
            nu1 = math.asin(_clamp(xtrack_left_m / max(l1, 0.1), -sin_cap, sin_cap))
            if p.xtrack_i <= 0:
                self.integrator_rad = 0.0
            elif abs(nu1) < p.xtrack_i_window_rad:
                # only near the track, so a capture from far away does not wind it up
                self.integrator_rad = _clamp(self.integrator_rad + nu1 * p.xtrack_i * self.dt_s,
                                             -p.xtrack_i_max_rad, p.xtrack_i_max_rad)
            nu = nu1 + self.integrator_rad + nu2
            mode = MODE_LINE

        bearing_to_b = math.atan2(b_ne[1] - pos_ne[1], b_ne[0] - pos_ne[0])
        nu = self._prevent_indecision(nu, bearing_to_b, heading)
        self.last_nu_rad = nu
        nu = _clamp(nu, -math.pi / 2, math.pi / 2)  # past 90 deg, sin(Nu) would shrink the turn
        a_lat = self.k_l1 * vg * vg / l1 * math.sin(nu)
        return L1Output(a_lat, nu, l1, -xtrack_left_m, self.integrator_rad, mode)

    # ----------------------------------------------------------------------------------------------
    # AP_L1_Control::update_loiter
    # ----------------------------------------------------------------------------------------------
    def loiter(self, pos_ne: Vec, ground_vel_ne: Vec, centre_ne: Vec, radius_m: float, clockwise: bool,
               heading_rad: float | None = None) -> L1Output:
        """Capture and fly the circle of `radius_m` about `centre_ne` (clockwise seen from above = right turns).
        `heading_rad` as in `waypoint` (used only when on the centre at zero speed, and for indecision)."""
        p = self.params
        direction = 1.0 if clockwise else -1.0  # ArduPilot's loiter_direction: +1 clockwise
        radius = abs(radius_m)
        vel = (float(ground_vel_ne[0]), float(ground_vel_ne[1]))
        speed = math.hypot(*vel)
        course = math.atan2(vel[1], vel[0])
        heading = course if heading_rad is None else heading_rad
        vg = max(speed, VG_MIN_LOITER_MPS)

        # the circle branch's PD gains: a second-order loop of period P and damping zeta on the radial error
        omega = 2.0 * math.pi / p.period_s
        kx = omega * omega
        kv = 2.0 * p.damping * omega
        l1 = self._l1_distance_m(vg)  # update_loiter has no dist_min

        a_air = (pos_ne[0] - centre_ne[0], pos_ne[1] - centre_ne[1])  # centre -> aircraft
        r = math.hypot(*a_air)
        if r > 0.1:
            radial = (a_air[0] / r, a_air[1] / r)
        elif speed < 0.1:  # on the centre: any radial will do; use the nose, then the velocity
            radial = (math.cos(heading), math.sin(heading))
        else:
            radial = (vel[0] / speed, vel[1] / speed)

        # capture: the L1 law towards the centre (Nu against the inbound radial)
        v_tangent_cw = _cross(radial, vel)  # velocity across the radial, positive clockwise
        v_inbound = -_dot(vel, radial)
        nu = math.atan2(v_tangent_cw, v_inbound)
        bearing_to_centre = math.atan2(centre_ne[1] - pos_ne[1], centre_ne[0] - pos_ne[0])
        nu = self._prevent_indecision(nu, bearing_to_centre, heading)
        self.last_nu_rad = nu
        nu = _clamp(nu, -math.pi / 2, math.pi / 2)
        a_capture = self.k_l1 * vg * vg / l1 * math.sin(nu)

        # circle: PD on the radial error and radial (outbound) speed, plus the centripetal term
        e_r = r - radius
        v_outbound = -v_inbound
        a_pd = e_r * kx + v_outbound * kv
        v_tangent = v_tangent_cw * direction  # positive when flying the loiter's way round
        if v_inbound < 0.0 and v_tangent < 0.0:
            # flying outwards the wrong way round: a negative PD demand would turn further the wrong way
            a_pd = max(a_pd, 0.0)
        a_centripetal = v_tangent * v_tangent / max(0.5 * radius, radius + e_r)
        a_circle = direction * (a_pd + a_centripetal)

        # switch where the two demands cross, so the hand-over is seamless; capture only from outside
        if e_r > 0.0 and direction * a_capture < direction * a_circle:
            return L1Output(a_capture, nu, l1, e_r, self.integrator_rad, MODE_LOITER_CAPTURE)
        return L1Output(a_circle, 0.0, l1, e_r, self.integrator_rad, MODE_LOITER_CIRCLE)


def bank_from_lateral_accel(a_lat_mps2: float, pitch_rad: float, bank_limit_rad: float, g: float = G_MPS2) -> float:
    """Bank for a lateral acceleration (AP_L1_Control::nav_roll_cd, then ArduPlane's roll limit).

    A balanced turn needs L sin(phi) = m a and L cos(phi) = m g cos(theta), so phi = atan(a / (g cos theta));
    theta is clamped to +-60 deg (as nav_roll_cd does) so that the division stays far from zero. nav_roll_cd then
    clamps to +-90 deg, and the caller's roll limit (ArduPlane's ROLL_LIMIT_DEG, 45 by default) applies last.
    """
    theta = _clamp(pitch_rad, -math.radians(60.0), math.radians(60.0))
    phi = math.atan(a_lat_mps2 / (g * math.cos(theta)))  # already within +-90 deg
    return _clamp(phi, -abs(bank_limit_rad), abs(bank_limit_rad))
