"""The navigation filter: what an autopilot's EKF makes of its IMU, GPS, barometer, magnetometer and pitot.

An error-state extended Kalman filter of the kind PX4's EKF2 and ArduPilot's EKF3 run, reduced to what a small
airplane needs. Equations: J. Sola, "Quaternion kinematics for the error-state Kalman filter" (2017), section 5
(IMU-driven error-state kinematics with the angular error in the body frame, q_true = q x Exp(dtheta)) and section 6
(observation Jacobians by the chain rule through the error state, injection, reset); the measurement models are
EKF2's (fuseAirspeed: TAS = |v - w|; fuseSideslip: the body-frame lateral over forward air velocity, observed as 0;
the 3-axis magnetometer against a known earth field; GPS position and velocity, baro height) and its delayed fusion
horizon with an output predictor (EKF2's "fusion time horizon", ArduPilot's EKF3 the same).

Nominal state: attitude quaternion q (body to NED, (w, x, y, z)), velocity v and position p in NED (m/s, m; down
positive), gyro bias b_g (rad/s), accelerometer bias b_a (m/s^2), horizontal wind w (north, east; m/s, where the
air goes). Error state (17): dtheta (body frame), dv, dp, db_g, db_a, dw; P is its covariance.

Prediction, with the IMU's delta angle da and delta velocity dv_m over dt (body frame):
    dth = da - b_g dt,  dvb = dv_m - b_a dt,  R = R(q),  R_m = R(q x Exp(dth / 2))    (the mid-interval attitude)
    v+ = v + R_m dvb + g dt,  p+ = p + (v + v+) dt / 2,  q+ = q x Exp(dth);  biases and wind constant
    F = I with  F[dth, dth] = Exp(dth)^T ~ I - [dth]x,  F[dth, db_g] = -I dt,
                F[dv, dth] = -R_m [dvb]x,  F[dv, db_a] = -R_m dt,  F[dp, dv] = I dt
    P+ = F P F^T + Q,  Q = diag(N_g^2 dt, R_m N_a^2 R_m^T dt, 0, s_bg^2 dt, s_ba^2 dt, s_w^2 dt)
(N_g, N_a: the IMU's angle and velocity random walks per body axis, rad/sqrt(s) and m/s/sqrt(s); the s_*: bias
and wind walks.)

Fusion: one scalar at a time (sequential fusion: the components' noises are independent), each with its sparse
Jacobian row h on the error state: S = h P h^T + r, K = P h^T / S, dx = K (z - z_pred), P <- P - K (P h^T)^T,
then dx is injected (q <- q x Exp(dx_theta), the rest added) and the error reset to zero (its Jacobian G = I -
[dx_theta / 2]x is left out, as EKF2 and Sola's common practice do). A measurement whose innovation is beyond
`gate_sigma` standard deviations is rejected (EKF2's *_GATE parameters, 5 sigma for GPS by default).
    GPS position n, e: h = 1 on dp_n, dp_e;     GPS velocity n, e, d: h = 1 on dv
    baro height -p_d: h = -1 on dp_d
    magnetometer, body axis i: m_b = R^T m_ned, with q_true = q Exp(dth): dm_b/ddth = [m_b]x, row i
    true airspeed |v_a|, v_a = v - (w_n, w_e, 0): h = v_a^T / |v_a| on dv, -(v_a_n, v_a_e) / |v_a| on dw
    sideslip v_ab_y / v_ab_x = 0, v_ab = R^T v_a: dv_ab/ddth = [v_ab]x, dv_ab/ddv = R^T, dv_ab/ddw = -R^T[:, :2]

The delayed horizon: the filter runs `delay_steps` guidance steps behind the present, where the GPS measurement that
arrives now belongs (PX4's EKF2_GPS_DELAY, ArduPilot's GPS lag); the other sensors' samples wait in the same queue
until the horizon reaches their time. What the laws read is the present: the horizon's state propagated through the
IMU samples since (`present`), which carries every correction forward at once (EKF2's output predictor follows the
horizon with a complementary filter instead; with no noise on the IMU the two agree).

Left out against EKF2 / EKF3: the earth field, magnetometer biases and declination as states (the field is known,
fwjsb.sensors.models.MagneticField), the vertical wind and terrain, the Earth's rotation and a round Earth (a flat NED
frame, as the simulated IMU is built in), the accelerometer's z bias coupling to the baro, GPS height, yaw from GPS,
optical flow and range finders, multiple IMU lanes, the mag yaw-only fusion mode and the height reset logic.
The covariance is kept symmetric after each step; its variances are floored at small positive values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwjsb.core.errors import InputError

G_MPS2 = 9.80665
N_STATES = 17
ATT, VEL, POS, GYRO_BIAS, ACCEL_BIAS, WIND = (slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12), slice(12, 15),
                                              slice(15, 17))
STATE_NAMES = ("att_x", "att_y", "att_z", "vel_n", "vel_e", "vel_d", "pos_n", "pos_e", "pos_d", "gyro_bias_x",
               "gyro_bias_y", "gyro_bias_z", "accel_bias_x", "accel_bias_y", "accel_bias_z", "wind_n", "wind_e")
# The most guidance steps the fusion horizon may lag the present by (the scenario check refuses more): every step
# re-propagates the present through them, so a 10 s delay at 2 kHz would cost 20,000 propagations a step
MAX_HORIZON_STEPS = 128
# GPS refused this long: reset to it (a choice of the order of EKF2's timeouts, e.g. EKF2_NOAID_TOUT)
GPS_RESET_AFTER_S = 5.0
AIR_DATA = [3, 4, 5, 15, 16]  # the error-state entries the airspeed depends on: velocity and wind
SIDESLIP = [0, 1, 2, 3, 4, 5, 15, 16]  # and the sideslip: attitude too
MIN_VARIANCE = 1e-12  # floor of P's diagonal: rounding must not make a variance negative
MIN_AIRSPEED_MPS = 3.0  # below this the airspeed and sideslip models are not fused (EKF2: 'not flying')

Quat = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]


# ---------------------------------------------------------------------------------------------------------------
# Quaternion algebra on plain floats (Sola 2017, section 1): the nominal path runs every step, where numpy's
# per-call cost is larger than the arithmetic
# ---------------------------------------------------------------------------------------------------------------
def quat_multiply(a: Quat, b: Quat) -> Quat:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def quat_exp(x: float, y: float, z: float) -> Quat:
    """Exp of a rotation vector (rad): the unit quaternion of that rotation."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-12:
        return (1.0, 0.5 * x, 0.5 * y, 0.5 * z)  # first order; normalised by the caller's product
    s = math.sin(0.5 * angle) / angle
    return (math.cos(0.5 * angle), x * s, y * s, z * s)


def quat_log(q: Quat) -> Vec3:
    """The rotation vector of a unit quaternion (its shortest rotation)."""
    w, x, y, z = q if q[0] >= 0.0 else (-q[0], -q[1], -q[2], -q[3])
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        return (2.0 * x, 2.0 * y, 2.0 * z)
    k = 2.0 * math.atan2(n, w) / n
    return (k * x, k * y, k * z)


def quat_normalise(q: Quat) -> Quat:
    n = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] * n, q[1] * n, q[2] * n, q[3] * n)


def quat_from_euler(phi: float, theta: float, psi: float) -> Quat:
    """Body to NED for roll phi, pitch theta, yaw psi (3-2-1)."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)


def euler_from_quat(q: Quat) -> Vec3:
    """(roll, pitch, yaw) of a body-to-NED quaternion; yaw in (-pi, pi]."""
    w, x, y, z = q
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def rotation(q: Quat) -> tuple[Vec3, Vec3, Vec3]:
    """The body-to-NED rotation matrix of q, by rows."""
    w, x, y, z = q
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
            (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
            (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)))


def rotate(r: tuple[Vec3, Vec3, Vec3], v: Vec3) -> Vec3:
    return (r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2], r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2])


def rotate_transposed(r: tuple[Vec3, Vec3, Vec3], v: Vec3) -> Vec3:
    return (r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2], r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
            r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2])


def _skew(v) -> np.ndarray:
    return np.array(((0.0, -v[2], v[1]), (v[2], 0.0, -v[0]), (-v[1], v[0], 0.0)))


# ---------------------------------------------------------------------------------------------------------------
# The filter
# ---------------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FilterTuning:
    """The filter's noise figures, SI units in the names. fwjsb sets them from the sensors it reads
    (fwjsb.sensors.models.filter_tuning: a filter tuned to its sensors, as a tuned autopilot is)."""

    gyro_noise_rad_sqrt_s: tuple[float, float, float]  # angle random walk per body axis: delta angle noise / sqrt(dt)
    accel_noise_mps_sqrt_s: tuple[float, float, float]  # velocity random walk per body axis
    gyro_bias_walk_rad_s_sqrt_s: float
    accel_bias_walk_mps2_sqrt_s: float
    wind_walk_mps_sqrt_s: float
    gps_pos_noise_m: float
    gps_vel_noise_mps: float
    gps_vel_down_noise_mps: float
    baro_noise_m: float
    mag_noise_gauss: tuple[float, float, float]  # per body axis
    airspeed_noise_mps: float  # at the reference airspeed; the caller may pass the figure at the measured one
    beta_noise_rad: float
    initial_tilt_rad: float  # roll and pitch, one sigma
    initial_yaw_rad: float
    initial_vel_mps: float
    initial_pos_m: float
    initial_gyro_bias_rad_s: float
    initial_accel_bias_mps2: float
    initial_wind_mps: float
    gate_sigma: float = 5.0

    def __post_init__(self):
        for name, value in self.__dict__.items():
            for x in value if isinstance(value, tuple) else (value,):
                if not (isinstance(x, float | int) and math.isfinite(x) and x >= 0.0):
                    raise InputError(f"sensors.filter.{name}", f"must be a finite number >= 0, got {value!r}")


class NavigationFilter:
    """The error-state EKF on the fusion horizon (module docstring). Call `predict` once per IMU interval, the
    `fuse_*` methods for the measurements that belong to the horizon's time, and `present(samples)` for the state
    brought forward through the IMU samples since."""

    def __init__(self, tuning: FilterTuning, mag_field_ned_gauss: Vec3):
        self.tuning = tuning
        self.mag_field = mag_field_ned_gauss
        self.P = np.zeros((N_STATES, N_STATES))
        self._F = np.eye(N_STATES)
        self._F_dt = None  # the interval F's constant blocks were set for
        self._mag_axis = 0  # the magnetometer axis fused next (one per call: fuse_mag)
        t = tuning
        self._q_rates = np.zeros(N_STATES)  # Q per second of prediction
        self._q_rates[ATT] = np.square(t.gyro_noise_rad_sqrt_s)  # body axes, as the attitude error is
        self._accel_q = tuple(x * x for x in t.accel_noise_mps_sqrt_s)  # body axes: rotated to NED at each step
        self._q_rates[GYRO_BIAS] = t.gyro_bias_walk_rad_s_sqrt_s ** 2
        self._q_rates[ACCEL_BIAS] = t.accel_bias_walk_mps2_sqrt_s ** 2
        self._q_rates[WIND] = t.wind_walk_mps_sqrt_s ** 2
        self.rejected = 0  # measurements the innovation gate refused
        self.accepted = 0
        self.resets = 0  # position and velocity resets to the GPS after it was refused too long (fuse_gps)
        self._gps_refused_since: float | None = None

    # --- state --------------------------------------------------------------------------------------------------
    def reset(self, q: Quat, v: Vec3, p: Vec3, gyro_bias: Vec3 = (0.0, 0.0, 0.0),
              accel_bias: Vec3 = (0.0, 0.0, 0.0), wind_ne: tuple[float, float] = (0.0, 0.0)) -> None:
        """Start from this estimate, with the tuning's initial standard deviations."""
        self.q, self.v, self.p = quat_normalise(q), tuple(v), tuple(p)
        self.gyro_bias, self.accel_bias, self.wind = tuple(gyro_bias), tuple(accel_bias), tuple(wind_ne)
        t = self.tuning
        sd = (t.initial_tilt_rad, t.initial_tilt_rad, t.initial_yaw_rad, *(t.initial_vel_mps,) * 3,
              *(t.initial_pos_m,) * 3, *(t.initial_gyro_bias_rad_s,) * 3, *(t.initial_accel_bias_mps2,) * 3,
              *(t.initial_wind_mps,) * 2)
        self.P = np.diag(np.maximum(np.square(sd), MIN_VARIANCE))
        self.rejected = 0

    # --- prediction ---------------------------------------------------------------------------------------------
    @staticmethod
    def propagate(q: Quat, v: Vec3, p: Vec3, gyro_bias: Vec3, accel_bias: Vec3, delta_angle: Vec3,
                  delta_velocity: Vec3, dt: float):
        """The nominal state after one IMU interval (module docstring): (q, v, p, dth, dvb, R_m)."""
        dth = (delta_angle[0] - gyro_bias[0] * dt, delta_angle[1] - gyro_bias[1] * dt,
               delta_angle[2] - gyro_bias[2] * dt)
        dvb = (delta_velocity[0] - accel_bias[0] * dt, delta_velocity[1] - accel_bias[1] * dt,
               delta_velocity[2] - accel_bias[2] * dt)
        r_mid = rotation(quat_multiply(q, quat_exp(0.5 * dth[0], 0.5 * dth[1], 0.5 * dth[2])))
        dv_ned = rotate(r_mid, dvb)
        v1 = (v[0] + dv_ned[0], v[1] + dv_ned[1], v[2] + dv_ned[2] + G_MPS2 * dt)
        p1 = (p[0] + 0.5 * (v[0] + v1[0]) * dt, p[1] + 0.5 * (v[1] + v1[1]) * dt, p[2] + 0.5 * (v[2] + v1[2]) * dt)
        q1 = quat_normalise(quat_multiply(q, quat_exp(*dth)))
        return q1, v1, p1, dth, dvb, r_mid

    def predict(self, delta_angle: Vec3, delta_velocity: Vec3, dt: float) -> None:
        self.q, self.v, self.p, dth, dvb, r_mid = self.propagate(self.q, self.v, self.p, self.gyro_bias,
                                                                 self.accel_bias, delta_angle, delta_velocity, dt)
        F = self._F
        if dt != self._F_dt:  # the blocks that depend on dt only
            F[ATT, GYRO_BIAS] = -dt * np.eye(3)
            F[POS, VEL] = dt * np.eye(3)
            self._q_step = self._q_rates * dt
            self._F_dt = dt
        x, y, z = dth
        F[ATT, ATT] = ((1.0, z, -y), (-z, 1.0, x), (y, -x, 1.0))  # I - [dth]x
        (a, b, c), (d, e, f), (g, h, i) = r_mid
        u, v, w = dvb  # -R_m [dvb]x, written out: row r of R_m times the columns of -[dvb]x
        F[VEL, ATT] = ((c * v - b * w, a * w - c * u, b * u - a * v), (f * v - e * w, d * w - f * u, e * u - d * v),
                       (i * v - h * w, g * w - i * u, h * u - g * v))
        F[VEL, ACCEL_BIAS] = ((-dt * a, -dt * b, -dt * c), (-dt * d, -dt * e, -dt * f), (-dt * g, -dt * h, -dt * i))
        P = F @ self.P @ F.T
        P.flat[::N_STATES + 1] += self._q_step
        qa = self._accel_q  # the accelerometer's noise in NED: R_m diag(qa) R_m^T dt
        P[VEL, VEL] += dt * np.array((
            (a * a * qa[0] + b * b * qa[1] + c * c * qa[2], a * d * qa[0] + b * e * qa[1] + c * f * qa[2],
             a * g * qa[0] + b * h * qa[1] + c * i * qa[2]),
            (a * d * qa[0] + b * e * qa[1] + c * f * qa[2], d * d * qa[0] + e * e * qa[1] + f * f * qa[2],
             d * g * qa[0] + e * h * qa[1] + f * i * qa[2]),
            (a * g * qa[0] + b * h * qa[1] + c * i * qa[2], d * g * qa[0] + e * h * qa[1] + f * i * qa[2],
             g * g * qa[0] + h * h * qa[1] + i * i * qa[2])))
        d = P.flat[::N_STATES + 1]
        np.maximum(d, MIN_VARIANCE, out=d)  # rounding must not leave a variance negative
        P += P.T
        P *= 0.5
        self.P = P

    # --- fusion -------------------------------------------------------------------------------------------------
    def _fuse(self, index, h, innovation: float, variance: float) -> bool:
        """One scalar measurement with Jacobian row h on the error-state entries `index` (a slice or a list);
        False: gated out."""
        P = self.P
        pht = P[:, index] @ h
        s = float(h @ pht[index]) + variance
        return self._update(pht, s, innovation)

    def _fuse_state(self, i: int, sign: float, innovation: float, variance: float) -> bool:
        """A measurement of one error-state entry (h = sign on entry i): the GPS and baro, without the matrix
        product."""
        pht = self.P[:, i] * sign
        return self._update(pht, float(self.P[i, i]) + variance, innovation)

    def _update(self, pht: np.ndarray, s: float, innovation: float) -> bool:
        if not s > 0.0 or innovation * innovation > self.tuning.gate_sigma ** 2 * s:
            self.rejected += 1
            return False
        self.accepted += 1
        k = pht / s
        self.P -= k[:, None] * pht
        self._inject(k * innovation)
        return True

    def _inject(self, dx: np.ndarray) -> None:
        x = dx.tolist()
        self.q = quat_normalise(quat_multiply(self.q, quat_exp(x[0], x[1], x[2])))
        self.v = (self.v[0] + x[3], self.v[1] + x[4], self.v[2] + x[5])
        self.p = (self.p[0] + x[6], self.p[1] + x[7], self.p[2] + x[8])
        self.gyro_bias = (self.gyro_bias[0] + x[9], self.gyro_bias[1] + x[10], self.gyro_bias[2] + x[11])
        self.accel_bias = (self.accel_bias[0] + x[12], self.accel_bias[1] + x[13], self.accel_bias[2] + x[14])
        self.wind = (self.wind[0] + x[15], self.wind[1] + x[16])

    def fuse_gps(self, pos_ne: tuple[float, float], vel_ned: Vec3, t_s: float = 0.0) -> None:
        """GPS position and velocity. Refused by the gate for longer than GPS_RESET_AFTER_S (a long outage in gusts,
        a heading gone wrong), the filter resets its horizontal position and its velocity to the GPS, as EKF2 does
        after its GNSS timeout (its reset of position and velocity to the measurement), rather than refusing the
        GPS for ever."""
        t = self.tuning
        r_pos, r_vel, r_down = t.gps_pos_noise_m ** 2, t.gps_vel_noise_mps ** 2, t.gps_vel_down_noise_mps ** 2
        accepted = self.accepted
        for i in range(2):
            self._fuse_state(6 + i, 1.0, pos_ne[i] - self.p[i], r_pos)
        for i, r in ((0, r_vel), (1, r_vel), (2, r_down)):
            self._fuse_state(3 + i, 1.0, vel_ned[i] - self.v[i], r)
        if self.accepted - accepted == 5:
            self._gps_refused_since = None
            return
        if self._gps_refused_since is None:
            self._gps_refused_since = t_s
        elif t_s - self._gps_refused_since > GPS_RESET_AFTER_S:
            self._reset_to_gps(pos_ne, vel_ned, r_pos, (r_vel, r_vel, r_down))
            self._gps_refused_since = None

    def _reset_to_gps(self, pos_ne, vel_ned, r_pos: float, r_vel) -> None:
        """Position (north, east) and velocity set to the GPS's, their covariance to its noise, uncorrelated."""
        self.p = (pos_ne[0], pos_ne[1], self.p[2])
        self.v = tuple(vel_ned)
        P = self.P
        for index, variance in ((6, r_pos), (7, r_pos), (3, r_vel[0]), (4, r_vel[1]), (5, r_vel[2])):
            P[index, :] = 0.0
            P[:, index] = 0.0
            P[index, index] = variance
        self.resets += 1

    def fuse_baro(self, height_m: float) -> None:
        self._fuse_state(8, -1.0, height_m + self.p[2], self.tuning.baro_noise_m ** 2)

    def fuse_mag(self, mag_body_gauss: Vec3) -> None:
        """One body axis of the magnetometer per call, x, y, z in turn: a third of the cost at each step, at a third
        of the sensor's rate per axis (the axes' errors are independent, so sequential fusion may spread them)."""
        i = self._mag_axis
        self._mag_axis = (i + 1) % 3
        m_b = rotate_transposed(rotation(self.q), self.mag_field)
        h = _skew(m_b)[i]
        self._fuse(ATT, h, mag_body_gauss[i] - m_b[i], self.tuning.mag_noise_gauss[i] ** 2)

    def _air_velocity(self) -> Vec3:
        return (self.v[0] - self.wind[0], self.v[1] - self.wind[1], self.v[2])

    def fuse_airspeed(self, tas_mps: float, noise_mps: float | None = None) -> None:
        va = self._air_velocity()
        speed = math.sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2])
        if speed < MIN_AIRSPEED_MPS or tas_mps < MIN_AIRSPEED_MPS:
            return
        h = np.array((va[0] / speed, va[1] / speed, va[2] / speed, -va[0] / speed, -va[1] / speed))
        noise = self.tuning.airspeed_noise_mps if noise_mps is None else noise_mps
        self._fuse(AIR_DATA, h, tas_mps - speed, noise * noise)

    def fuse_sideslip(self) -> None:
        """The synthetic sideslip: the body-frame air velocity's lateral over forward part is observed as 0."""
        r = rotation(self.q)
        va = self._air_velocity()
        u, vy, w = rotate_transposed(r, va)
        if u < MIN_AIRSPEED_MPS:
            return
        beta = vy / u
        # d(vy/u) = (d vy - beta d u) / u, with d v_ab = [v_ab]x ddth + R^T ddv - R^T[:, :2] ddw
        dvab_dth = _skew((u, vy, w))
        rt = np.array(r).T
        row = (np.concatenate((dvab_dth[1], rt[1], -rt[1, :2])) - beta * np.concatenate((dvab_dth[0], rt[0],
                                                                                           -rt[0, :2]))) / u
        self._fuse(SIDESLIP, row, -beta, self.tuning.beta_noise_rad ** 2)

    # --- the present -----------------------------------------------------------------------------------------------
    def present(self, samples) -> tuple[Quat, Vec3, Vec3]:
        """(q, v, p) brought from the horizon to the present through the IMU samples since: (delta angle, delta
        velocity, dt) each."""
        q, v, p = self.q, self.v, self.p
        for delta_angle, delta_velocity, dt in samples:
            q, v, p, *_ = self.propagate(q, v, p, self.gyro_bias, self.accel_bias, delta_angle, delta_velocity, dt)
        return q, v, p

    def standard_deviations(self) -> list[float]:
        return np.sqrt(np.diag(self.P)).tolist()
