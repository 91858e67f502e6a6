"""What the autopilot knows: sensor models, and what its estimator makes of them, between the true state and a law.

In flight (fwjsb/flight/loop.py, a scenario's `sensors:` block): every law reads measure()'s state; the inner loops
read the truth plus the estimate's attitude and gyro errors of the same guidance step (plants/jsbsim/plant.py
set_sensor_errors); the fault monitor and the recorder's unsuffixed columns are the truth, `<field>_meas` what the
law read, `nav_*` the filter's own states and standard deviations. docs/sensors.md has the presets' table;
fwjsb/sensors/presets.py their figures and sources.

A law in fwjsb reads a `ReducedState`. With sensors on, it reads the state a small autopilot would have instead of
the truth: `Sensors.measure(true_state, wind)` returns a `ReducedState` with the same fields. The sensors:

    IMU              delta angle and delta velocity over each guidance step, built from the true motion (below),
                     + bias (turn-on, random walk) x dt + white noise of the source's per-sample sigma / sqrt(f_imu)
                     rad/sqrt(s) (m/s/sqrt(s)) x sqrt(dt): the integral of the source's samples at its rate
    GPS              horizontal position, 3-D velocity: delayed truth + first-order Markov errors, at its rate
    barometer        height: truth + white noise, at its rate
    magnetometer     the earth field (MagneticField, constant per flight) in body axes + white noise, at its rate
    pitot            dynamic pressure q = rho V^2 / 2 + white noise (optionally low-passed, as AP_Airspeed does),
                     V = sqrt(2 q / rho): its noise grows as the airplane slows

What the law reads, with `estimator: ekf` (every preset's default; fwjsb/sensors/ekf.py):

    x_m, y_m, h_m, gamma_rad, course_rad, ground_speed_mps    the filter's position and velocity, at the present
    phi_rad, theta_rad, psi_rad                                the filter's attitude, at the present
    p_rad_s, q_rad_s, r_rad_s, accel_x_mps2                    the present true rates and specific force plus the
                                                               IMU's errors over the step (bias, the samples' noise),
                                                               less the filter's bias estimate
    alpha_rad, beta_rad    ArduPlane's (AP_AHRS::update_AOA_SSA) from the filter's velocity, wind and attitude
    v_mps                  the pitot's airspeed;  t_s, thrust_n  the clock; no thrust sensor (passed through)

With `estimator: fill_in` (judgement, for cheap sweeps): position and altitude the raw GPS and baro samples, gamma,
course and ground speed from the raw GPS velocity, the attitude and heading the truth plus fwjsb's made-up slow
error and white noise (presets.ESTIMATE_FILL_IN), the rates and accel_x as the filter's but with no bias estimate,
alpha and beta from the raw GPS velocity and the true wind (+ an optional error).

The IMU is built from the true motion between two guidance steps in the flat NED frame the filter uses: the delta
angle is the rotation between the two true attitudes, Log(q0^-1 q1), and the delta velocity the body-frame
specific force that turns the true velocity v0 into v1 at the mid-interval attitude, R_m^T (v1 - v0 - g dt). So a
noise-free IMU integrated by the filter's own prediction (ekf.NavigationFilter.propagate) gives back the true
attitude and velocity exactly; the Earth's rotation and JSBSim's gravity model (a few hundredths of a m/s^2) are
left out, as both autopilots' EKFs leave them out. The IMU sits at the centre of gravity (no lever arm).

Sampling. `measure` is called once per guidance step of dt_s. Each sensor has its own rate: it takes a new sample
at the first guidance step at least one of its periods after its last sample (so never faster than its rate; the
first call always samples) and holds it in between. The IMU is integrated over every guidance step; the fill-in's
attitude, heading and wind estimates are fresh at every step. A rate of math.inf means every step. The GPS samples
the truth of `round(gps_delay_s / dt_s)` steps ago, kept in a queue; before the queue has filled it reports the state
given to reset(). The filter runs that many steps behind (its fusion horizon) and brings its state to the present.

Randomness. One numpy Generator per sensor, all spawned from `seed`: the same seed gives bit-identical
measurements, and changing one sensor's figures (or scaling all of them) leaves the other sensors' draws as they
were. Every error is Gaussian; where a source draws uniform noise (ArduPilot's rand_float() in [-1, 1]) the preset
uses the Gaussian of the same standard deviation, amplitude / sqrt(3).

A first-order Gauss-Markov error, updated every T seconds with correlation time tau and stationary standard
deviation sigma, is e <- phi e + sigma sqrt(1 - phi^2) w, phi = exp(-T / tau), w ~ N(0, 1); it starts from its
stationary distribution. tau = 0 is white noise. PX4 writes the same process as e <- a e + b w per sample (its
SensorGpsSim: a = 0.76, b = 0.016 m at 8 Hz); then tau = T / ln(1/a) and sigma = b / sqrt(1 - a^2).

Choices where the sources were silent (each is said again where it is made):
- The filter is tuned to the sensors it reads (filter_tuning): its process and measurement noises are the sensors'
  own figures, with floors where a figure is 0, as a well-tuned autopilot's would be; EKF2's and EKF3's shipped
  defaults (docs/sensors.md) are wider.
- The magnetic field is IGRF's dipole at the scenario's origin (MagneticField.dipole); the simulators use the WMM,
  and the filter is told the same field, as EKF2 reads the same tables: only the field's direction matters here.
- The fill-in's wind estimate is the true horizontal wind plus an optional Markov error (0 in every preset).
- The GPS gives horizontal position only; the altitude is the barometer's (ArduPilot's default height source,
  EK3_SRC1_POSZ = Baro). The GPS velocity is three-dimensional.
- Airspeed: a negative measured q (possible only near zero airspeed) is clipped to 0, giving 0 m/s. ArduPilot
  takes |q| (sitl_airspeed.cpp), PX4's simulator keeps the sign; clipping is what an autopilot's airspeed would report.
- Angles are not re-wrapped: heading and course keep the branch of the true value (the point-mass plant reports an
  unwrapped heading; a measurement must not jump by 2 pi where the truth does not).
- On the point-mass plant the IMU's attitude is (0, theta, psi) and its velocity the paper's kinematics: the filter
  runs there as on the airplane, with no sideslip to fuse against a wind the paper's model does not have.
"""

from __future__ import annotations

import math
import numbers
from collections import deque
from dataclasses import dataclass, field, fields, replace

import numpy as np

from fwjsb.core.errors import InputError
from fwjsb.core.states import ReducedState
from fwjsb.sensors.ekf import (
    STATE_NAMES,
    FilterTuning,
    NavigationFilter,
    euler_from_quat,
    quat_exp,
    quat_from_euler,
    quat_log,
    quat_multiply,
    rotate_transposed,
    rotation,
)

G_MPS2 = 9.80665  # standard gravity, converts a pressure noise into an altitude noise
RHO_SL_KG_M3 = 1.225  # ISA sea level (fwjsb.airframe.model.RHO_SL): the scenarios fly near sea level

_NOISE = {"noise": True}  # field metadata: a noise figure, multiplied by SensorConfig.scale()


def _noise(default: float = 0.0):
    return field(default=default, metadata=_NOISE)


MIN_RATE_HZ = 1e-3  # a sensor read less than once in 1000 s is not a sensor (and 1/rate must stay finite)
# The largest figure a scenario may set, by unit: far beyond any real sensor (the presets' largest figure is 0.14
# rad/s), small enough that the measured state stays a number a law can read.
FIGURE_CAPS = (("_rad_s", 10.0), ("_rad_s_sqrt_s", 10.0), ("_rad", math.pi), ("_mps", 100.0), ("_m", 1000.0),
               ("_pa", 1000.0), ("_mps2", 100.0), ("_mps2_sqrt_s", 100.0), ("_gauss", 10.0),
               ("airspeed_filter_weight", 1.0), ("gps_delay_s", 10.0), ("_s", 1e6))  # a correlation time ~forever
ESTIMATORS = ("ekf", "fill_in")


@dataclass(frozen=True)
class SensorConfig:
    """Every number of the sensor layer, SI units in the names. The defaults are perfect sensors sampled at every
    guidance step (rates math.inf, no noise, no delay) feeding the navigation filter and ArduPlane's 20 Hz alpha
    estimate; `truth=True` (preset `none`) bypasses the layer: measure() returns the true state object itself."""

    truth: bool = False  # True: no sensors at all; every other field is ignored
    estimator: str = "ekf"  # ekf: the navigation filter (fwjsb/sensors/ekf.py); fill_in: raw fields + made-up errors

    # IMU: the per-sample figures at the source's sample rate imu_rate_hz (inf: the figures are per guidance step).
    # Accelerometer: white noise per sample and axis, a bias drawn at reset (turn-on) plus a random walk.
    imu_rate_hz: float = math.inf
    accel_noise_x_mps2: float = _noise()
    accel_noise_y_mps2: float = _noise()
    accel_noise_z_mps2: float = _noise()
    accel_bias_turn_on_mps2: float = _noise()
    accel_bias_walk_mps2_sqrt_s: float = _noise()

    # Gyro. White noise per sample and axis (body x: p, y: q, z: r); a bias per axis drawn once at reset (turn-on)
    # plus a random walk: b <- b + walk sqrt(dt) w.
    gyro_noise_x_rad_s: float = _noise()
    gyro_noise_y_rad_s: float = _noise()
    gyro_noise_z_rad_s: float = _noise()
    gyro_bias_turn_on_rad_s: float = _noise()
    gyro_bias_walk_rad_s_sqrt_s: float = _noise()

    # GPS: horizontal position with a first-order Markov error (per axis: stationary sigma, correlation time;
    # tau 0 is white), velocity with the same form (horizontal and down sigma, one tau), at its rate, delayed.
    gps_rate_hz: float = math.inf
    gps_delay_s: float = 0.0
    gps_pos_noise_m: float = _noise()
    gps_pos_tau_s: float = 0.0
    gps_vel_noise_mps: float = _noise()
    gps_vel_noise_down_mps: float = _noise()
    gps_vel_tau_s: float = 0.0

    # Pitot: dynamic pressure q = rho V^2 / 2 plus white noise, at its rate; V = sqrt(2 max(q, 0) / rho), so the
    # airspeed noise is q_noise / (rho V): it grows as the airplane slows.
    airspeed_rate_hz: float = math.inf
    pitot_noise_pa: float = _noise()
    air_density_kg_m3: float = RHO_SL_KG_M3

    # Pitot: the weight of a new pressure sample in a first-order low-pass (AP_Airspeed: 0.3); 1: no filter.
    airspeed_filter_weight: float = 1.0

    # Barometric altitude: truth plus white noise, at its rate.
    baro_rate_hz: float = math.inf
    baro_noise_m: float = _noise()

    # Magnetometer: the earth field in body axes plus white noise per axis, at its rate.
    mag_rate_hz: float = math.inf
    mag_noise_x_gauss: float = _noise()
    mag_noise_y_gauss: float = _noise()
    mag_noise_z_gauss: float = _noise()

    # The fill-in's estimates (at every guidance step): truth + a slow first-order Markov error + white noise.
    # Attitude: roll and pitch, each with its own error; heading: yaw. Wind: the true horizontal wind + a Markov
    # error per axis. The navigation filter ignores them.
    attitude_error_sigma_rad: float = _noise()
    attitude_error_tau_s: float = 0.0
    attitude_noise_rad: float = _noise()
    heading_error_sigma_rad: float = _noise()
    heading_error_tau_s: float = 0.0
    heading_noise_rad: float = _noise()
    wind_error_sigma_mps: float = _noise()
    wind_error_tau_s: float = 0.0

    # ArduPlane's alpha and beta (AP_AHRS::update_AOA_SSA): "don't update at more than 20Hz" (now - last < 50 ms:
    # return), and 0 below 2 m/s of air-relative speed ("do not calculate if speed is too low").
    alpha_rate_hz: float = 20.0
    alpha_min_airspeed_mps: float = 2.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "truth":
                if not isinstance(value, bool):
                    raise InputError(f"sensors.{f.name}", f"must be true or false, got {value!r}")
                continue
            if f.name == "estimator":
                if value not in ESTIMATORS:
                    raise InputError("sensors.estimator", f"must be one of {', '.join(ESTIMATORS)}, got {value!r:.40}")
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value):
                raise InputError(f"sensors.{f.name}", f"must be a number, got {value!r}")
            if f.name.endswith("_hz"):
                if not value >= MIN_RATE_HZ:
                    raise InputError(f"sensors.{f.name}", f"must be >= {MIN_RATE_HZ:g} Hz (a rate above the guidance "
                                     f"rate samples at every step), got {value}")
            elif f.name == "airspeed_filter_weight":
                if not 0.0 < value <= 1.0:
                    raise InputError(f"sensors.{f.name}", f"must be > 0 and <= 1 (1: no filter), got {value}")
            elif f.name == "air_density_kg_m3":
                if not 0.1 <= value <= 2.0:
                    raise InputError(f"sensors.{f.name}", f"must be within 0.1-2 kg/m^3, got {value}")
            else:
                cap = next((c for suffix, c in FIGURE_CAPS if f.name.endswith(suffix)), math.inf)
                if not 0.0 <= value <= cap:
                    raise InputError(f"sensors.{f.name}", f"must be within 0-{cap:g} (a sensor, not a random number "
                                     f"generator), got {value}")

    def scale(self, factor: float) -> SensorConfig:
        """This configuration with every noise figure (white noise, bias, Markov sigma) times factor; rates,
        delays and correlation times unchanged. For a noise-level study: scale(0) is noise-free, scale(2) twice
        the preset; with the same seed the white and Markov errors scale exactly (each sensor draws the same
        unit normals whatever its figures)."""
        if not 0.0 <= factor < math.inf:
            raise InputError("sensors.scale", f"the factor must be >= 0 and finite, got {factor}")
        return replace(self, **{name: getattr(self, name) * factor for name in NOISE_FIELDS})


NOISE_FIELDS = tuple(f.name for f in fields(SensorConfig) if f.metadata.get("noise"))
SETTINGS = tuple(f.name for f in fields(SensorConfig) if f.name not in ("truth", "estimator"))  # overridable


def with_overrides(config: SensorConfig, **overrides: float) -> SensorConfig:
    """config with the named figures replaced (a scenario's `sensors:` overrides). An unknown name is an
    InputError naming it and the known ones."""
    import difflib

    for name in overrides:
        if name not in SETTINGS:
            close = difflib.get_close_matches(name, SETTINGS, n=1)
            raise InputError(f"sensors.{name}", "unknown sensor setting" + (
                f" (did you mean {close[0]}?)" if close else f"; known: {', '.join(sorted(SETTINGS))}"))
    return replace(config, **overrides)


# ---------------------------------------------------------------------------------------------------------------
# The models
# ---------------------------------------------------------------------------------------------------------------

# one Generator each, in this order (new streams go at the end, so the older ones keep their draws)
_STREAMS = ("gyro", "gps", "airspeed", "baro", "attitude", "heading", "wind", "accel", "mag", "filter")


class _UnitNormals:
    """N(0, 1) draws from one seeded stream, fetched in blocks (indexing a Python list is far cheaper than one
    numpy call per draw). The sequence depends only on the seed and how many were drawn."""

    _BLOCK = 512

    def __init__(self, seed_sequence: np.random.SeedSequence):
        self._rng = np.random.default_rng(seed_sequence)
        self._block: list[float] = []
        self._i = 0

    def draw(self) -> float:
        if self._i == len(self._block):
            self._block = self._rng.standard_normal(self._BLOCK).tolist()
            self._i = 0
        self._i += 1
        return self._block[self._i - 1]


class _GaussMarkov:
    """A first-order Gauss-Markov error updated every period_s: e <- phi e + sigma sqrt(1 - phi^2) w,
    phi = exp(-period / tau) (tau 0: white), started from its stationary distribution N(0, sigma^2)."""

    def __init__(self, sigma: float, tau_s: float, period_s: float, w0: float):
        self.phi = math.exp(-period_s / tau_s) if tau_s > 0.0 else 0.0
        self.drive = sigma * math.sqrt(1.0 - self.phi * self.phi)
        self.value = sigma * w0

    def step(self, w: float) -> float:
        self.value = self.phi * self.value + self.drive * w
        return self.value


class _Clock:
    """When a sensor of rate_hz takes a sample: at the first call, then at the first guidance step at least one
    period after its last sample (never faster than its rate)."""

    def __init__(self, rate_hz: float, dt_s: float):
        self.period_steps = 1.0 / (rate_hz * dt_s)  # 0 for rate inf: every step
        self.last_step: int | None = None
        # the interval it really samples at: a whole number of guidance steps, at least one
        self.interval_s = max(1, math.ceil(self.period_steps - 1e-9)) * dt_s

    def due(self, step: int) -> bool:
        if self.last_step is None or step - self.last_step >= self.period_steps - 1e-9:
            self.last_step = step
            return True
        return False


def _wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def ned_to_body(phi: float, theta: float, psi: float, n: float, e: float, d: float) -> tuple[float, float, float]:
    """A NED vector in body axes (x forward, y right, z down) for the Euler angles roll phi, pitch theta, yaw psi
    (3-2-1): the transpose of the body-to-NED rotation Rz(psi) Ry(theta) Rx(phi)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    x = ct * cp * n + ct * sp * e - st * d
    y = (sf * st * cp - cf * sp) * n + (sf * st * sp + cf * cp) * e + sf * ct * d
    z = (cf * st * cp + sf * sp) * n + (cf * st * sp - sf * cp) * e + cf * ct * d
    return x, y, z


def ardupilot_alpha_beta(v_ned_mps: tuple[float, float, float], wind_ned_mps: tuple[float, float, float],
                         phi: float, theta: float, psi: float, min_speed_mps: float = 2.0) -> tuple[float, float]:
    """ArduPlane's angle of attack and sideslip (AP_AHRS::update_AOA_SSA): the velocity minus the wind, rotated
    into body axes with the attitude; alpha = atan(w / u) (0 unless u > 0), beta = asin(v / |V|); both 0 below
    min_speed_mps of air-relative speed."""
    u, v, w = ned_to_body(phi, theta, psi, v_ned_mps[0] - wind_ned_mps[0], v_ned_mps[1] - wind_ned_mps[1],
                          v_ned_mps[2] - wind_ned_mps[2])
    speed = math.sqrt(u * u + v * v + w * w)
    if speed < min_speed_mps:
        return 0.0, 0.0
    alpha = math.atan(w / u) if u > 0.0 else 0.0
    return alpha, math.asin(max(-1.0, min(1.0, v / speed)))


def true_velocity_ned_mps(s: ReducedState) -> tuple[float, float, float]:
    """The inertial velocity (north, east, down) a ReducedState implies: ground speed along the course, and a climb
    of ground speed tan(gamma) (gamma is the inertial flight-path angle, atan2(climb, horizontal speed))."""
    return (s.ground_speed_mps * math.cos(s.course_rad), s.ground_speed_mps * math.sin(s.course_rad),
            -s.ground_speed_mps * math.tan(s.gamma_rad))


# ---------------------------------------------------------------------------------------------------------------
# The magnetic field, the IMU and the estimator faults
# ---------------------------------------------------------------------------------------------------------------
# IGRF-13 (epoch 2020) degree-1 Gauss coefficients, nT: the dipole part of the earth's field
IGRF13_G10_NT, IGRF13_G11_NT, IGRF13_H11_NT = -29404.8, -1450.9, 4652.5


@dataclass(frozen=True)
class MagneticField:
    """The earth field at the flight's origin, NED, gauss; constant over a flight (a flight spans a few km)."""

    north_gauss: float
    east_gauss: float
    down_gauss: float

    @classmethod
    def dipole(cls, latitude_rad: float = 0.0, longitude_rad: float = 0.0) -> MagneticField:
        """IGRF-13's dipole (degree 1) at the ground: with colatitude c and longitude l,
        X = -(g10 sin c - (g11 cos l + h11 sin l) cos c), Y = g11 sin l - h11 cos l, Z = -2 (g10 cos c + (g11 cos l +
        h11 sin l) sin c) (north, east, down; the gradient of the degree-1 potential). At (0, 0): 0.294 N, -0.047 E,
        0.029 D gauss. The WMM differs by the higher degrees (here some 20 deg in inclination): the filter is told
        the same field, so only its geometry matters."""
        c, lon = 0.5 * math.pi - latitude_rad, longitude_rad
        g11 = IGRF13_G11_NT * math.cos(lon) + IGRF13_H11_NT * math.sin(lon)
        north = -(IGRF13_G10_NT * math.sin(c) - g11 * math.cos(c))
        east = IGRF13_G11_NT * math.sin(lon) - IGRF13_H11_NT * math.cos(lon)
        down = -2.0 * (IGRF13_G10_NT * math.cos(c) + g11 * math.sin(c))
        return cls(north * 1e-5, east * 1e-5, down * 1e-5)  # 1 gauss = 1e5 nT

    @property
    def ned(self) -> tuple[float, float, float]:
        return (self.north_gauss, self.east_gauss, self.down_gauss)


@dataclass(frozen=True)
class SensorEvent:
    """An estimator fault (a scenario's sensors.events): from start_s for duration_s (inf: to the end).
    gps_outage: no GPS sample; mag_disturbance: `vector` gauss added to the magnetometer's body axes; gyro_bias_step:
    `vector` rad/s added to the gyro bias for the window."""

    kind: str
    start_s: float
    duration_s: float = math.inf
    vector: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def active(self, t_s: float) -> bool:
        return self.start_s <= t_s < self.start_s + self.duration_s


EVENT_KINDS = ("gps_outage", "mag_disturbance", "gyro_bias_step")


def per_step_sigma(per_sample_sigma: float, rate_hz: float, dt_s: float) -> float:
    """The noise of the mean of a source's samples over one step: per-sample sigma / sqrt(f dt), at least one
    sample per step (a rate of inf: the figure is per guidance step). An IMU slower than the guidance (the paper's
    1 kHz point-mass flights on PX4 SIH's 200 Hz IMU) gives each step one sample's noise: held samples are not
    modelled."""
    samples = rate_hz * dt_s
    return per_sample_sigma / math.sqrt(samples) if math.isfinite(samples) and samples > 1.0 else per_sample_sigma


class _Imu:
    """Delta angle and delta velocity over each guidance step (module docstring): from the true motion, with the
    biases and the integrated white noise of the source's samples."""

    def __init__(self, c: SensorConfig, dt_s: float, gyro: _UnitNormals, accel: _UnitNormals):
        self.dt = dt_s
        self._gyro, self._accel = gyro.draw, accel.draw
        # the white noise of a step's delta angle / velocity: sigma / sqrt(f) per sqrt(s), x sqrt(dt)
        self.gyro_sd = [per_step_sigma(s, c.imu_rate_hz, dt_s) * dt_s for s in (
            c.gyro_noise_x_rad_s, c.gyro_noise_y_rad_s, c.gyro_noise_z_rad_s)]
        self.accel_sd = [per_step_sigma(s, c.imu_rate_hz, dt_s) * dt_s for s in (
            c.accel_noise_x_mps2, c.accel_noise_y_mps2, c.accel_noise_z_mps2)]
        self.gyro_walk = c.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(dt_s)
        self.accel_walk = c.accel_bias_walk_mps2_sqrt_s * math.sqrt(dt_s)
        self.gyro_bias = [c.gyro_bias_turn_on_rad_s * self._gyro() for _ in range(3)]
        self.accel_bias = [c.accel_bias_turn_on_mps2 * self._accel() for _ in range(3)]
        self.extra_gyro_bias = [0.0, 0.0, 0.0]  # a gyro_bias_step event's
        # the errors over the last step (sample()); before the first, the turn-on biases alone
        self.rate_error: tuple[float, float, float] = tuple(self.gyro_bias)
        self.accel_x_error = self.accel_bias[0]
        self._last: tuple | None = None  # (quaternion, velocity NED) of the last true state

    def start(self, s: ReducedState) -> None:
        self._last = (quat_from_euler(s.phi_rad, s.theta_rad, s.psi_rad), true_velocity_ned_mps(s))

    def sample(self, s: ReducedState) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(delta angle, delta velocity) from the last true state to s, body axes."""
        q1, v1 = quat_from_euler(s.phi_rad, s.theta_rad, s.psi_rad), true_velocity_ned_mps(s)
        q0, v0 = self._last
        self._last = (q1, v1)
        dt, gyro, accel = self.dt, self._gyro, self._accel
        dth = quat_log(quat_multiply((q0[0], -q0[1], -q0[2], -q0[3]), q1))
        r_mid = rotation(quat_multiply(q0, quat_exp(0.5 * dth[0], 0.5 * dth[1], 0.5 * dth[2])))
        dvb = rotate_transposed(r_mid, (v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2] - G_MPS2 * dt))
        gb, ab, extra = self.gyro_bias, self.accel_bias, self.extra_gyro_bias
        for i in range(3):
            gb[i] += self.gyro_walk * gyro()
            ab[i] += self.accel_walk * accel()
        gyro_error = [(gb[i] + extra[i]) * dt + self.gyro_sd[i] * gyro() for i in range(3)]
        accel_error = [ab[i] * dt + self.accel_sd[i] * accel() for i in range(3)]
        # what the rate loops and the laws read: the gyro's and accelerometer's errors over the step (bias and the
        # mean of the samples' noise) on the present true rate and specific force, as a fast-sampled, lightly
        # filtered gyro gives them (not the step's mean motion, which lags by half a step)
        self.rate_error = (gyro_error[0] / dt, gyro_error[1] / dt, gyro_error[2] / dt)
        self.accel_x_error = accel_error[0] / dt
        return (tuple(dth[i] + gyro_error[i] for i in range(3)), tuple(dvb[i] + accel_error[i] for i in range(3)))


# The floors of the filter's noise figures where a sensor's figure is 0 (perfect sensors): the filter must still
# admit what its own models leave out (the trapezoidal position step, a sideslip the rudder loop leaves, the wind's
# changes), and a zero variance would make its gain singular.
# The bias walks' floors keep the bias states able to learn a bias that appears in flight (a gyro_bias_step) on a
# preset whose gyro has none; the magnetometer's floor keeps a few tenths of a degree of heading error inside the gate
# on a preset whose magnetometer has no noise.
FILTER_FLOORS = dict(gyro_noise_rad_sqrt_s=1e-5, accel_noise_mps_sqrt_s=1e-3, gyro_bias_walk_rad_s_sqrt_s=1e-4,
                     accel_bias_walk_mps2_sqrt_s=1e-4, gps_pos_noise_m=0.02, gps_vel_noise_mps=0.02,
                     gps_vel_down_noise_mps=0.02, baro_noise_m=0.02, mag_noise_gauss=2e-3, airspeed_noise_mps=0.05)
INITIAL_GYRO_BIAS_FLOOR_RAD_S = 0.002  # ~0.1 deg/s: an in-flight start knows its gyro bias only this well
WIND_WALK_MPS_SQRT_S = 0.05  # EKF2_WIND_NSD's default: the wind's changes the filter allows for
BETA_NOISE_RAD = 0.02  # the sideslip the rudder loop leaves: < 0.5 deg in steady wind, 0.8 deg RMS in light turbulence
INITIAL_SD = dict(initial_tilt_rad=math.radians(0.5), initial_yaw_rad=math.radians(2.0), initial_vel_mps=0.2,
                  initial_pos_m=0.5, initial_wind_mps=1.0)  # an in-flight start; EKF2_ANGERR_INIT 0.1 rad on the ground


MAX_VARIANCE_INFLATION = 16.0  # at most 4x the sigma


def _markov_variance_inflation(tau_s: float, period_s: float) -> float:
    """How much more a Markov error of correlation tau weighs than white noise of the same sigma, sampled every
    period: (1 + a) / (1 - a), a = exp(-period / tau), the long-run variance of its mean. The filter fuses each
    sample as if independent; inflating its variance by this keeps it from trusting a correlated error."""
    if tau_s <= 0.0:
        return 1.0
    a = math.exp(-period_s / tau_s)
    # capped: an error correlated for ever (a constant bias) cannot be averaged out at all, and an unbounded
    # inflation would make the filter ignore an accurate GPS (100 m of assumed noise for a 2.5 cm error)
    return min((1.0 + a) / (1.0 - a), MAX_VARIANCE_INFLATION)


def filter_tuning(c: SensorConfig, dt_s: float, airspeed_mps: float) -> FilterTuning:
    """The filter tuned to these sensors: each noise figure the sensor's own, in the filter's units (module
    docstring), floored (FILTER_FLOORS)."""
    gps_period = max(1, math.ceil(1.0 / (c.gps_rate_hz * dt_s) - 1e-9)) * dt_s
    vel_gain = 1.0  # math.sqrt(_markov_variance_inflation(c.gps_vel_tau_s, gps_period))
    floor_g, floor_a = FILTER_FLOORS["gyro_noise_rad_sqrt_s"], FILTER_FLOORS["accel_noise_mps_sqrt_s"]
    raw = dict(
        gyro_bias_walk_rad_s_sqrt_s=c.gyro_bias_walk_rad_s_sqrt_s,
        accel_bias_walk_mps2_sqrt_s=c.accel_bias_walk_mps2_sqrt_s,
        gps_pos_noise_m=c.gps_pos_noise_m * math.sqrt(_markov_variance_inflation(c.gps_pos_tau_s, gps_period)),
        gps_vel_noise_mps=c.gps_vel_noise_mps * vel_gain, gps_vel_down_noise_mps=c.gps_vel_noise_down_mps * vel_gain,
        baro_noise_m=c.baro_noise_m,
        airspeed_noise_mps=c.pitot_noise_pa / (c.air_density_kg_m3 * max(airspeed_mps, 1.0)),
    )
    tuned = {name: max(value, FILTER_FLOORS[name]) for name, value in raw.items()}
    # the random walks that give the IMU's delta angle and velocity noise over a step: per-step sigma x sqrt(dt)
    tuned["gyro_noise_rad_sqrt_s"] = tuple(max(per_step_sigma(s, c.imu_rate_hz, dt_s) * math.sqrt(dt_s), floor_g)
                                           for s in (c.gyro_noise_x_rad_s, c.gyro_noise_y_rad_s, c.gyro_noise_z_rad_s))
    tuned["mag_noise_gauss"] = tuple(max(s, FILTER_FLOORS["mag_noise_gauss"]) for s in (
        c.mag_noise_x_gauss, c.mag_noise_y_gauss, c.mag_noise_z_gauss))
    tuned["accel_noise_mps_sqrt_s"] = tuple(max(per_step_sigma(s, c.imu_rate_hz, dt_s) * math.sqrt(dt_s), floor_a)
                                            for s in (c.accel_noise_x_mps2, c.accel_noise_y_mps2, c.accel_noise_z_mps2))
    return FilterTuning(**tuned, wind_walk_mps_sqrt_s=WIND_WALK_MPS_SQRT_S, beta_noise_rad=BETA_NOISE_RAD,
                        initial_gyro_bias_rad_s=max(c.gyro_bias_turn_on_rad_s, INITIAL_GYRO_BIAS_FLOOR_RAD_S),
                        initial_accel_bias_mps2=max(c.accel_bias_turn_on_mps2, 1e-3), **INITIAL_SD)


def filter_errors(true_state: ReducedState, nav: NavigationFilter) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(attitude, velocity, position) error of the filter's state against the truth, in its error-state terms
    (q_true = q Exp(dtheta), NED velocity and position): what its covariance's first 9 rows describe."""
    s, qe = true_state, nav.q
    qt = quat_from_euler(s.phi_rad, s.theta_rad, s.psi_rad)
    attitude = np.array(quat_log(quat_multiply((qe[0], -qe[1], -qe[2], -qe[3]), qt)))
    velocity = np.array(true_velocity_ned_mps(s)) - np.array(nav.v)
    position = np.array((s.x_m, s.y_m, -s.h_m)) - np.array(nav.p)
    return attitude, velocity, position


NAV_COLUMNS = ("nav_wind_north_mps", "nav_wind_east_mps", "nav_gyro_bias_x_rad_s", "nav_gyro_bias_y_rad_s",
               "nav_gyro_bias_z_rad_s", "nav_accel_bias_x_mps2", "nav_accel_bias_y_mps2", "nav_accel_bias_z_mps2",
               "imu_gyro_bias_x_rad_s", "imu_gyro_bias_y_rad_s", "imu_gyro_bias_z_rad_s", "imu_accel_bias_x_mps2",
               "imu_accel_bias_y_mps2", "imu_accel_bias_z_mps2", "nav_gate_refusals", "nav_gps_resets",
               *(f"nav_sd_{name}_{unit}" for name, unit in zip(STATE_NAMES, (
                   "rad", "rad", "rad", "mps", "mps", "mps", "m", "m", "m", "rad_s", "rad_s", "rad_s", "mps2", "mps2",
                   "mps2", "mps", "mps"), strict=True)))


class Sensors:
    """The sensor layer of one flight: `measure(true_state, wind)` once per guidance step of dt_s returns what the
    autopilot knows. Seeded: the same config, seed and inputs give bit-identical measurements."""

    def __init__(self, config: SensorConfig, seed: int, dt_s: float, events: tuple[SensorEvent, ...] = (),
                 magnetic_field: MagneticField | None = None):
        if not 0.0 < dt_s < math.inf:
            raise InputError("sensors.dt_s", f"the guidance step must be > 0, got {dt_s}")
        self.config = config
        self.seed = seed
        self.dt_s = dt_s
        self.events = tuple(events)
        self.field = magnetic_field or MagneticField.dipole()
        self.gps_delay_steps = int(round(config.gps_delay_s / dt_s))
        self.uses_filter = not config.truth and config.estimator == "ekf"
        # what the recorder adds to the `_meas` columns: the filter's states and standard deviations
        self.columns = NAV_COLUMNS if self.uses_filter else ()
        self._needs_reset = True

    def reset(self, true_state: ReducedState, wind_ned_mps: tuple[float, float, float]) -> None:
        """Start a flight at true_state: new turn-on biases and estimator errors (from the seed), clocks that sample
        at the next measure(), a GPS delay queue filled with true_state, and the filter started near true_state."""
        c, dt = self.config, self.dt_s
        self._needs_reset = False
        if c.truth:
            return
        self._step = 0
        self._last_t_s, self._last = math.nan, None
        self._rand = {name: _UnitNormals(s) for name, s in zip(_STREAMS, np.random.SeedSequence(self.seed).spawn(
            len(_STREAMS)), strict=True)}
        gyro, gps, att, hdg, wind = (self._rand[k].draw for k in ("gyro", "gps", "attitude", "heading", "wind"))

        self._imu = _Imu(c, dt, self._rand["gyro"], self._rand["accel"])
        self._imu.start(true_state)

        self._clocks = {name: _Clock(rate, dt) for name, rate in (
            ("gps", c.gps_rate_hz), ("airspeed", c.airspeed_rate_hz), ("baro", c.baro_rate_hz),
            ("alpha", c.alpha_rate_hz), ("mag", c.mag_rate_hz))}
        gps_period = self._clocks["gps"].interval_s  # the GPS errors step once per GPS sample
        self._gps_pos_error = [_GaussMarkov(c.gps_pos_noise_m, c.gps_pos_tau_s, gps_period, gps()) for _ in range(2)]
        self._gps_vel_error = [_GaussMarkov(sigma, c.gps_vel_tau_s, gps_period, gps())
                               for sigma in (c.gps_vel_noise_mps, c.gps_vel_noise_mps, c.gps_vel_noise_down_mps)]
        x, y = true_state.x_m, true_state.y_m
        self._gps_queue = deque([(x, y, *true_velocity_ned_mps(true_state))] * (self.gps_delay_steps + 1),
                                maxlen=self.gps_delay_steps + 1)

        self._attitude_error = [_GaussMarkov(c.attitude_error_sigma_rad, c.attitude_error_tau_s, dt, att())
                                for _ in range(2)]  # roll, pitch
        self._heading_error = _GaussMarkov(c.heading_error_sigma_rad, c.heading_error_tau_s, dt, hdg())
        self._wind_error = [_GaussMarkov(c.wind_error_sigma_mps, c.wind_error_tau_s, dt, wind()) for _ in range(2)]

        # the held samples, set at the first measure() (every clock is due then)
        self._gps_xy = (x, y)
        self._gps_vel = (0.0, 0.0, 0.0)
        self._airspeed = 0.0
        self._pressure_pa: float | None = None  # the pitot's (filtered) dynamic pressure
        self._baro_h = 0.0
        self._mag = (0.0, 0.0, 0.0)
        self._alpha_beta = (0.0, 0.0)
        if self.uses_filter:
            self._start_filter(true_state, wind_ned_mps)

    def _start_filter(self, s: ReducedState, wind_ned_mps) -> None:
        """The filter's first estimate: the truth (and the IMU's true biases) plus an error drawn from its initial
        covariance (an autopilot that has been flying a while, with the tuning's initial standard deviations)."""
        tuning = filter_tuning(self.config, self.dt_s, s.v_mps)
        self.filter = NavigationFilter(tuning, self.field.ned)
        draw = self._rand["filter"].draw
        t = tuning
        error = (t.initial_tilt_rad * draw(), t.initial_tilt_rad * draw(), t.initial_yaw_rad * draw())
        q = quat_multiply(quat_from_euler(s.phi_rad, s.theta_rad, s.psi_rad), quat_exp(*error))
        v = tuple(vi + t.initial_vel_mps * draw() for vi in true_velocity_ned_mps(s))
        p = (s.x_m + t.initial_pos_m * draw(), s.y_m + t.initial_pos_m * draw(), -s.h_m + t.initial_pos_m * draw())
        wind = (wind_ned_mps[0] + t.initial_wind_mps * draw(), wind_ned_mps[1] + t.initial_wind_mps * draw())
        # the biases too: the IMU's true turn-on biases, known to the initial standard deviations
        gyro_bias = tuple(b + t.initial_gyro_bias_rad_s * draw() for b in self._imu.gyro_bias)
        accel_bias = tuple(b + t.initial_accel_bias_mps2 * draw() for b in self._imu.accel_bias)
        self.filter.reset(q, v, p, gyro_bias, accel_bias, wind)
        self._horizon: deque = deque()  # per step since the horizon: (imu sample, dt, samples taken then)

    # --- the sensors, each at its rate ------------------------------------------------------------------------------
    def _sample(self, s: ReducedState) -> dict:
        """Take this step's samples (those due); returns the new ones by sensor name."""
        c, k, clocks, rand = self.config, self._step, self._clocks, self._rand
        new = {}
        # GPS: the truth of gps_delay_steps ago, with its errors, at its rate (none during an outage)
        self._gps_queue.append((s.x_m, s.y_m, *true_velocity_ned_mps(s)))
        if clocks["gps"].due(k) and not self._event("gps_outage", s.t_s):
            gps = rand["gps"].draw
            x, y, vn, ve, vd = self._gps_queue[0]
            ex, ey = (e.step(gps()) for e in self._gps_pos_error)
            evn, eve, evd = (e.step(gps()) for e in self._gps_vel_error)
            self._gps_xy = (x + ex, y + ey)
            self._gps_vel = (vn + evn, ve + eve, vd + evd)
            new["gps"] = (self._gps_xy, self._gps_vel)

        # pitot: q = rho V^2 / 2 + noise, optionally low-passed; V from q, negative q clipped to 0
        if clocks["airspeed"].due(k):
            rho = c.air_density_kg_m3
            q_pa = 0.5 * rho * s.v_mps * s.v_mps + c.pitot_noise_pa * rand["airspeed"].draw()
            w = c.airspeed_filter_weight
            self._pressure_pa = q_pa if self._pressure_pa is None or w == 1.0 else (
                (1.0 - w) * self._pressure_pa + w * q_pa)
            self._airspeed = math.sqrt(2.0 * max(self._pressure_pa, 0.0) / rho)
            new["airspeed"] = self._airspeed

        if clocks["baro"].due(k):
            self._baro_h = s.h_m + c.baro_noise_m * rand["baro"].draw()
            new["baro"] = self._baro_h

        if clocks["mag"].due(k):
            mag = rand["mag"].draw
            b = ned_to_body(s.phi_rad, s.theta_rad, s.psi_rad, *self.field.ned)
            sd = (c.mag_noise_x_gauss, c.mag_noise_y_gauss, c.mag_noise_z_gauss)
            extra = self._event_vector("mag_disturbance", s.t_s)
            self._mag = tuple(b[i] + extra[i] + sd[i] * mag() for i in range(3))
            new["mag"] = self._mag

        # the IMU over the step that ended now (none at the first call: there is no step yet)
        if k > 0:
            step = self._event_vector("gyro_bias_step", s.t_s)
            self._imu.extra_gyro_bias = list(step)
            new["imu"] = self._imu.sample(s)
        return new

    def _event(self, kind: str, t_s: float) -> bool:
        return any(e.kind == kind and e.active(t_s) for e in self.events)

    def _event_vector(self, kind: str, t_s: float) -> tuple[float, float, float]:
        """The sum of the vectors of the events of this kind acting now."""
        total = [0.0, 0.0, 0.0]
        for e in self.events:
            if e.kind == kind and e.active(t_s):
                for i in range(3):
                    total[i] += e.vector[i]
        return tuple(total)

    # --- what the law reads -------------------------------------------------------------------------------------------
    def measure(self, true_state: ReducedState, wind_ned_mps: tuple[float, float, float]) -> ReducedState:
        """What the autopilot knows at this guidance step (the true state itself for preset none)."""
        c, s = self.config, true_state
        if c.truth:
            return s
        if self._needs_reset:
            self.reset(s, wind_ned_mps)
        if s.t_s == self._last_t_s:  # asked again at the same instant (a flight's start): the same answer
            return self._last
        new = self._sample(s)
        state = self._from_filter(s, new) if self.uses_filter else self._fill_in(s, wind_ned_mps)
        self._step += 1
        self._last_t_s, self._last = s.t_s, state
        return state

    def _rates_and_accel(self, s: ReducedState, gyro_bias=(0.0, 0.0, 0.0), accel_bias=(0.0, 0.0, 0.0)):
        """(p, q, r, accel x): the true rates and specific force with the IMU's errors over the last step (none
        before the first step), less the bias estimate."""
        e, ea = self._imu.rate_error, self._imu.accel_x_error
        return (s.p_rad_s + e[0] - gyro_bias[0], s.q_rad_s + e[1] - gyro_bias[1], s.r_rad_s + e[2] - gyro_bias[2],
                s.accel_x_mps2 + ea - accel_bias[0])

    def _fill_in(self, s: ReducedState, wind_ned_mps) -> ReducedState:
        """The raw fields and fwjsb's made-up estimate errors (module docstring)."""
        c, rand = self.config, self._rand
        p, q, r, accel_x = self._rates_and_accel(s)

        att, hdg, wind_rand = rand["attitude"].draw, rand["heading"].draw, rand["wind"].draw
        phi = s.phi_rad + self._attitude_error[0].step(att()) + c.attitude_noise_rad * att()
        theta = s.theta_rad + self._attitude_error[1].step(att()) + c.attitude_noise_rad * att()
        psi = s.psi_rad + self._heading_error.step(hdg()) + c.heading_noise_rad * hdg()
        wind_est = (wind_ned_mps[0] + self._wind_error[0].step(wind_rand()),
                    wind_ned_mps[1] + self._wind_error[1].step(wind_rand()), 0.0)  # horizontal, as an EKF's

        # ArduPlane's alpha and beta from the GPS velocity, the wind estimate and the attitude estimate, <= 20 Hz
        if self._clocks["alpha"].due(self._step):
            self._alpha_beta = ardupilot_alpha_beta(self._gps_vel, wind_est, phi, theta, psi,
                                                    c.alpha_min_airspeed_mps)
        return self._state(s, self._gps_xy, self._baro_h, self._gps_vel, (phi, theta, psi), (p, q, r), accel_x)

    def _from_filter(self, s: ReducedState, new: dict) -> ReducedState:
        """The filter's present estimate: the horizon advanced by this step's samples, then brought forward."""
        f = self.filter
        if "imu" in new:
            self._horizon.append((new, self.dt_s))
        while len(self._horizon) > self.gps_delay_steps:  # the step that has reached the horizon
            samples, dt = self._horizon.popleft()
            da, dv = samples["imu"]
            f.predict(da, dv, dt)
            self._fuse(samples)
        if "gps" in new:  # the GPS measures the truth of the horizon's time (its delay ago)
            f.fuse_gps(*new["gps"], t_s=s.t_s)
        q, v, p = f.present((entry["imu"][0], entry["imu"][1], dt) for entry, dt in self._horizon)
        phi, theta, psi = euler_from_quat(q)
        rates_accel = self._rates_and_accel(s, f.gyro_bias, f.accel_bias)
        if self._clocks["alpha"].due(self._step):
            self._alpha_beta = ardupilot_alpha_beta(v, (f.wind[0], f.wind[1], 0.0), phi, theta, psi,
                                                    self.config.alpha_min_airspeed_mps)
        return self._state(s, (p[0], p[1]), -p[2], v, (phi, theta, psi), rates_accel[:3], rates_accel[3])

    def _fuse(self, samples: dict) -> None:
        f = self.filter
        if "baro" in samples:
            f.fuse_baro(samples["baro"])
        if "mag" in samples:
            f.fuse_mag(samples["mag"])
        if "airspeed" in samples:
            speed = samples["airspeed"]
            f.fuse_airspeed(speed, self.config.pitot_noise_pa / (self.config.air_density_kg_m3 * max(speed, 1.0))
                            if self.config.pitot_noise_pa > 0.0 else None)
            f.fuse_sideslip()

    def _state(self, s: ReducedState, xy, h, vel, attitude, rates, accel_x) -> ReducedState:
        """The ReducedState a law reads; gamma, course and ground speed from the velocity; heading and course in the
        truth's branch."""
        vn, ve, vd = vel
        ground_speed = math.hypot(vn, ve)
        course = s.course_rad + _wrap_pi(math.atan2(ve, vn) - s.course_rad)
        phi, theta, psi = attitude
        psi = s.psi_rad + _wrap_pi(psi - s.psi_rad)
        alpha, beta = self._alpha_beta
        return ReducedState(
            t_s=s.t_s, v_mps=self._airspeed, gamma_rad=math.atan2(-vd, ground_speed), theta_rad=theta,
            q_rad_s=rates[1], alpha_rad=alpha, x_m=xy[0], y_m=xy[1], h_m=h, psi_rad=psi, course_rad=course,
            ground_speed_mps=ground_speed, phi_rad=phi, beta_rad=beta, p_rad_s=rates[0], r_rad_s=rates[2],
            thrust_n=s.thrust_n, accel_x_mps2=accel_x)

    def nav_row(self) -> tuple:
        """The filter's wind and biases, the IMU's true biases, the measurements its gate has refused and its resets
        to the GPS so far, and its standard deviations (NAV_COLUMNS; they are the fusion horizon's: the GPS delay
        ago, where the covariance is computed)."""
        if not self.uses_filter:
            return ()
        f, imu = self.filter, self._imu
        return (*f.wind, *f.gyro_bias, *f.accel_bias,
                *(imu.gyro_bias[i] + imu.extra_gyro_bias[i] for i in range(3)), *imu.accel_bias,
                float(f.rejected), float(f.resets), *f.standard_deviations())
