"""What the autopilot knows: sensor models and estimates between the true state and a law.

In flight (fwjsb/flight/loop.py, a scenario's `sensors:` block): every law reads measure()'s state; the inner loops
read the
truth plus the estimate's attitude and gyro errors of the same guidance step (plants/jsbsim/plant.py
set_sensor_errors); the fault monitor and the recorder's unsuffixed columns are the truth, `<field>_meas` what the
law read. docs/sensors.md has the presets' table.

A law in fwjsb reads a `ReducedState`. With sensors on, it reads the state a small autopilot would have instead of
the truth: `Sensors.measure(true_state, wind)` returns a `ReducedState` with the same fields, each made the way a
Pixhawk makes it. Per field:

    field                 where the autopilot gets it                      model here
    x_m, y_m              GPS position                                     delayed truth + first-order Markov error
    h_m                   barometer                                        truth + white noise
    v_mps                 pitot (differential pressure q)                  V = sqrt(2 q_meas / rho), q_meas = q + noise
    gamma_rad             GPS velocity: atan2(climb, horizontal speed)     from the measured GPS velocity
    course_rad            GPS velocity: atan2(east, north)                 from the measured GPS velocity
    ground_speed_mps      GPS velocity: horizontal speed                   from the measured GPS velocity
    phi_rad, theta_rad    attitude estimate (EKF)                          truth + slow Markov error + white noise
    psi_rad               heading estimate (EKF)                           truth + slow Markov error + white noise
    p_rad_s, q_rad_s, r_rad_s  gyro                                        truth + bias (turn-on, random walk) + white
    alpha_rad, beta_rad   ArduPlane's estimate (AP_AHRS::update_AOA_SSA)   body-frame (GPS velocity - wind estimate)
    t_s, thrust_n         the clock; no thrust sensor                      passed through
    accel_x_mps2          accelerometer x (TECS's speed rate)              passed through (no accelerometer model yet)

Sampling. `measure` is called once per guidance step of dt_s. Each sensor has its own rate: it takes a new sample
at the first guidance step at least one of its periods after its last sample (so never faster than its rate; the
first call always samples) and holds it in between. The gyro, the attitude, heading and wind estimates are fresh
at every guidance step (every source's IMU and estimator run faster than a law). A rate of math.inf means every
step. The GPS samples the truth of `round(gps_delay_s / dt_s)` steps ago, kept in a queue; before the queue has
filled it reports the state given to reset().

Randomness. One numpy Generator per sensor, all spawned from `seed`: the same seed gives bit-identical
measurements, and changing one sensor's figures (or scaling all of them) leaves the other sensors' draws as they
were. Every error is Gaussian; where a source draws uniform noise (ArduPilot's rand_float() in [-1, 1]) the preset
uses the Gaussian of the same standard deviation, amplitude / sqrt(3).

A first-order Gauss-Markov error, updated every T seconds with correlation time tau and stationary standard
deviation sigma, is e <- phi e + sigma sqrt(1 - phi^2) w, phi = exp(-T / tau), w ~ N(0, 1); it starts from its
stationary distribution. tau = 0 is white noise. PX4 writes the same process as e <- a e + b w per sample (its
SensorGpsSim: a = 0.76, b = 0.016 m at 8 Hz); then tau = T / ln(1/a) and sigma = b / sqrt(1 - a^2).

Choices where the issue was silent (each is said again where it is made):
- The attitude and heading estimates are truth + error, not a filter of the IMU; no source simulates an EKF's
  error, so the presets share fwjsb's fill-in (ESTIMATE_FILL_IN below). No accelerometer is modelled: nothing
  here integrates one. The sources' accelerometer figures are in the preset comments for a future filter.
- The wind estimate is the true horizontal wind plus an optional Markov error (0 in every preset). Its vertical
  part is 0: ArduPilot's and PX4's EKFs estimate horizontal wind only, so a vertical gust is an error of the
  estimated alpha, as on the airplane.
- The GPS gives horizontal position only; the altitude is the barometer's (ArduPilot's default height source,
  EK3_SRC1_POSZ = Baro; PX4's EKF2 defaults to GPS height and fuses the baro too). The GPS velocity is
  three-dimensional (gamma and alpha need its vertical part).
- alpha and beta use the measured GPS velocity (delayed, held), as the brief asks. ArduPlane uses its EKF velocity,
  which the EKF brings to the current time with the IMU; this estimate is therefore worse in a turn than
  ArduPlane's by the GPS delay and hold. With a perfect GPS (rate inf, delay 0, no noise) it is JSBSim's alpha
  (within what its 20 Hz hold moves; tested). On the point-mass plant it is not the model's theta - gamma: the
  paper's kinematics (x' = v cos psi, y' = v sin psi, h' = v sin gamma) are not a velocity vector of magnitude v,
  and the paper's law in paper mode (k_v 50, exact sign, 1 kHz) does not survive the 20 Hz hold (overspeed within
  half a second); the practical mode, or alpha_rate_hz raised, flies there.
- Airspeed: a negative measured q (possible only near zero airspeed) is clipped to 0, giving 0 m/s. ArduPilot
  takes |q| (sitl_airspeed.cpp), PX4's simulator keeps the sign; clipping is what an autopilot's airspeed would report.
- Angles are not re-wrapped: heading and course keep the branch of the true value (the point-mass plant reports an
  unwrapped heading; a measurement must not jump by 2 pi where the truth does not).
"""

from __future__ import annotations

import math
import numbers
from collections import deque
from dataclasses import dataclass, field, fields, replace

import numpy as np

from fwjsb.core.errors import InputError
from fwjsb.core.states import ReducedState

G_MPS2 = 9.80665  # standard gravity, converts a pressure noise into an altitude noise
RHO_SL_KG_M3 = 1.225  # ISA sea level (fwjsb.airframe.model.RHO_SL): the scenarios fly near sea level

_NOISE = {"noise": True}  # field metadata: a noise figure, multiplied by SensorConfig.scale()


def _noise(default: float = 0.0):
    return field(default=default, metadata=_NOISE)


MIN_RATE_HZ = 1e-3  # a sensor read less than once in 1000 s is not a sensor (and 1/rate must stay finite)
# The largest figure a scenario may set, by unit: far beyond any real sensor (the presets' largest figure is 0.14
# rad/s), small enough that the measured state stays a number a law can read.
FIGURE_CAPS = (("_rad_s", 10.0), ("_rad_s_sqrt_s", 10.0), ("_rad", math.pi), ("_mps", 100.0), ("_m", 1000.0),
               ("_pa", 1000.0), ("gps_delay_s", 10.0), ("_s", 1e6))  # a correlation time may be ~forever


@dataclass(frozen=True)
class SensorConfig:
    """Every number of the sensor layer, SI units in the names. The defaults are perfect sensors sampled at every
    guidance step (rates math.inf, no noise, no delay) feeding ArduPlane's 20 Hz alpha estimate; `truth=True`
    (preset `none`) bypasses the layer: measure() returns the true state object itself."""

    truth: bool = False  # True: no sensors at all; every other field is ignored

    # Gyro, read at every guidance step. White noise per sample and axis (body x: p, y: q, z: r); a bias per axis
    # drawn once at reset (turn-on) plus a random walk: b <- b + walk sqrt(dt) w.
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

    # Barometric altitude: truth plus white noise, at its rate.
    baro_rate_hz: float = math.inf
    baro_noise_m: float = _noise()

    # Estimates (at every guidance step): truth + a slow first-order Markov error + white noise. Attitude: roll and
    # pitch, each with its own error; heading: yaw. Wind: the true horizontal wind + a Markov error per axis.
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
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value):
                raise InputError(f"sensors.{f.name}", f"must be a number, got {value!r}")
            if f.name.endswith("_hz"):
                if not value >= MIN_RATE_HZ:
                    raise InputError(f"sensors.{f.name}", f"must be >= {MIN_RATE_HZ:g} Hz (a rate above the guidance "
                                     f"rate samples at every step), got {value}")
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
SETTINGS = tuple(f.name for f in fields(SensorConfig) if f.name != "truth")  # what a scenario may override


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
# Presets. Each figure cites the file and the parameter or function it comes from (PX4/PX4-Autopilot,
# PX4/PX4-SITL_gazebo-classic, ArduPilot/ardupilot, as stored in 2025-2026). Per-sample figures are at the
# source's own sample rate. Read the sources before changing a number.
# ---------------------------------------------------------------------------------------------------------------

# No source simulates an estimator's error: these are fwjsb's fill-in for a healthy EKF on a small airplane, the
# same for every preset (roll/pitch within about a degree, heading within a few degrees, errors that wander over
# tens of seconds). The wind estimate is the truth (no error) in every preset.
ESTIMATE_FILL_IN = dict(
    attitude_error_sigma_rad=math.radians(0.5), attitude_error_tau_s=10.0, attitude_noise_rad=math.radians(0.1),
    heading_error_sigma_rad=math.radians(2.0), heading_error_tau_s=30.0, heading_noise_rad=math.radians(0.2),
)


def _markov_tau_s(a: float, period_s: float) -> float:
    """The correlation time of e <- a e + b w applied every period_s."""
    return period_s / math.log(1.0 / a)


def _markov_sigma(a: float, b: float) -> float:
    """The stationary standard deviation of e <- a e + b w."""
    return b / math.sqrt(1.0 - a * a)


# PX4 SIH as SITL (docs: SENS_EN_GPSSIM/BAROSIM/ARSPDSIM 1): simulator_sih/sih.cpp makes the IMU, the
# sensor_*_sim modules the GPS, barometer and pitot.
_PX4_GPS_PERIOD_S = 0.125  # sensor_gps_sim/SensorGpsSim.cpp init(): ScheduleOnInterval(125_ms), "8 Hz"
PX4_SIH = SensorConfig(
    # sih.cpp Sih::reconstruct_sensors_signals: gyro = _w_B + noiseGauss3f(0.14f, 0.07f, 0.03f), per IMU sample;
    # no gyro bias there (filled in: 0, as the source). Its accelerometer: noiseGauss3f(0.5f, 1.7f, 1.4f) m/s^2.
    gyro_noise_x_rad_s=0.14, gyro_noise_y_rad_s=0.07, gyro_noise_z_rad_s=0.03,
    # SensorGpsSim.cpp Run() with SensorGpsSim.hpp "Gauss-Markov noise parameters, rate-corrected from GZBridge
    # (30 Hz) to SIH (8 Hz)": position n <- _pos_markov_time n + _pos_random_walk _pos_noise_amplitude w =
    # 0.76 n + 0.02 * 0.8 w (tau 0.456 s, sigma 0.0246 m; down x1.5, unused: h is the baro's); velocity
    # v <- _vel_markov_time v + _vel_noise_density _vel_noise_amplitude w = 0.54 v + 0.4 * 0.05 w (tau 0.203 s,
    # sigma 0.0238 m/s; down x1.2). It samples the current ground truth: no delay.
    gps_rate_hz=1.0 / _PX4_GPS_PERIOD_S, gps_delay_s=0.0,
    gps_pos_noise_m=_markov_sigma(0.76, 0.02 * 0.8), gps_pos_tau_s=_markov_tau_s(0.76, _PX4_GPS_PERIOD_S),
    gps_vel_noise_mps=_markov_sigma(0.54, 0.4 * 0.05), gps_vel_noise_down_mps=1.2 * _markov_sigma(0.54, 0.4 * 0.05),
    gps_vel_tau_s=_markov_tau_s(0.54, _PX4_GPS_PERIOD_S),
    # sensor_airspeed_sim/SensorAirspeedSim.cpp: ScheduleOnInterval(125_ms) "8 Hz"; diff_pressure_noise =
    # generate_wgn() * 0.01f hPa = 1 Pa. (sih.cpp's own send_airspeed, 20 Hz TAS + 0.2 m/s, is the other path.)
    airspeed_rate_hz=8.0, pitot_noise_pa=1.0,
    # sensor_baro_sim/SensorBaroSim.cpp: ScheduleOnInterval(50_ms) "20 Hz"; abs_pressure_noise = 1.f * y1 "1 Pa
    # RMS noise" -> 1 Pa / (rho g) = 0.083 m. (Its polar Box-Muller is fed N(0,1) instead of U(0,1): y1 has std
    # 1.009 and mean -0.085 Pa; ignored.) The old sih.cpp baro, generate_wgn() * 0.14f m, is gone from sih.cpp.
    baro_rate_hz=20.0, baro_noise_m=1.0 / (RHO_SL_KG_M3 * G_MPS2),
    **ESTIMATE_FILL_IN,
)

# PX4 SITL on Gazebo classic (PX4-SITL_gazebo-classic), the plane model, at the world's step of 4 ms
# (worlds/empty.world: max_step_size 0.004, real_time_update_rate 250) at which the IMU and GPS plugins run.
_GAZEBO_STEP_S = 0.004
PX4_GAZEBO = SensorConfig(
    # The ADIS16448 figures (include/gazebo_imu_plugin.h kDefaultAdis*, and models/plane/plane.sdf.jinja until
    # commit 70683dc, 2025-03-06): gyroscopeNoiseDensity 3.394e-4 rad/s/sqrt(Hz), per sample at 250 Hz
    # 3.394e-4 / sqrt(0.004) = 5.37e-3 rad/s (gazebo_imu_plugin.cpp addNoise: sigma_g_d = density / sqrt(dt));
    # gyroscopeTurnOnBiasSigma 0.0087 rad/s; gyroscopeRandomWalk 3.8785e-5 rad/s^2/sqrt(Hz), a Markov bias with
    # gyroscopeBiasCorrelationTime 1000 s, here a pure random walk (over a 300 s flight the walk's variance is 1.33
    # times the Markov bias's).
    # Accelerometer: 0.004 m/s^2/sqrt(Hz), walk 0.006, turn-on 0.196 m/s^2. Since 70683dc the defaults are an
    # IIM42653's (gyro 8.73e-4 rad/s/sqrt(Hz) = 0.0138 rad/s per sample, no bias, no walk).
    gyro_noise_x_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S), gyro_noise_y_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S),
    gyro_noise_z_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S),
    gyro_bias_turn_on_rad_s=0.0087, gyro_bias_walk_rad_s_sqrt_s=3.8785e-5,
    # gazebo_gps_plugin.cpp/.h with models/gps/gps.sdf: update_rate 5 Hz (kDefaultUpdateRate 5), gps_delay_ 0.12 s
    # (a delay buffer, quantised here to dt). Position: gps_bias += gpsXYRandomWalk sqrt(dt) w dt - gps_bias /
    # gps_corellation_time_ at every 4 ms world step, with gps_corellation_time_ = 60 "s" used as a count of steps:
    # a Markov error with a = 59/60 per step (tau 0.238 s) and b = 2.0 * sqrt(0.004) * 0.004 = 5.06e-4 m, sigma
    # 2.78e-3 m; the white part gpsXYNoiseDensity 2e-4 sqrt(dt) = 1.3e-5 m is dropped. Velocity: white,
    # gpsVXYNoiseDensity 0.2 * sqrt(dt) = 0.0126 m/s, gpsVZNoiseDensity 0.4 * sqrt(dt) = 0.0253 m/s (the plugin
    # multiplies its "density" by sqrt(dt), so the per-sample figure is far below 0.2).
    gps_rate_hz=5.0, gps_delay_s=0.12,
    gps_pos_noise_m=_markov_sigma(59.0 / 60.0, 2.0 * math.sqrt(_GAZEBO_STEP_S) * _GAZEBO_STEP_S),
    gps_pos_tau_s=_markov_tau_s(59.0 / 60.0, _GAZEBO_STEP_S),
    gps_vel_noise_mps=0.2 * math.sqrt(_GAZEBO_STEP_S), gps_vel_noise_down_mps=0.4 * math.sqrt(_GAZEBO_STEP_S),
    gps_vel_tau_s=0.0,
    # gazebo_airspeed_plugin.cpp: parentSensor_->SetUpdateRate(10.0); diff_pressure_stddev_ 0.01 hPa = 1 Pa
    # (DiffPressureStdev, not set by models/airspeed/airspeed.sdf).
    airspeed_rate_hz=10.0, pitot_noise_pa=1.0,
    # gazebo_barometer_plugin.cpp: pubRate 50 (plane.sdf.jinja; DEFAULT_PUB_RATE 50); abs_pressure_noise = 1.0f *
    # y1 "1 Pa RMS noise" (the same polar-form quirk as PX4's SensorBaroSim) -> 1 Pa / (rho g) = 0.083 m.
    baro_rate_hz=50.0, baro_noise_m=1.0 / (RHO_SL_KG_M3 * G_MPS2),
    **ESTIMATE_FILL_IN,
)

# ArduPilot SITL (libraries/SITL and the SITL backends), default parameters.
_UNIFORM_TO_SIGMA = 1.0 / math.sqrt(3.0)  # rand_float() is uniform in [-1, 1] (AP_Math): std 1/sqrt(3)
_AP_GYRO_SIGMA = math.radians(0.04) * _UNIFORM_TO_SIGMA
ARDUPILOT_SITL = SensorConfig(
    # AP_InertialSensor_SITL.cpp generate_gyro(): p += radians(0.04f) * rand_float() ("minimum gyro noise is less
    # than 1 bit") plus radians(SIM_GYR1_RND) * throttle with motors on, SIM_GYR1_RND default 0 (SITL.cpp
    # var_ins): sigma = radians(0.04) / sqrt(3) = 4.0e-4 rad/s on each axis. SIM_GYR1_BIAS 0. Not modelled: the
    # gyro drift SIM_DRIFT_SPEED 0.05 deg/s per minute over SIM_DRIFT_TIME 5 min (SITL.cpp), a deterministic
    # ramp the EKF's gyro-bias states remove. Accelerometer: 0.01 * rand_float() m/s^2, SIM_ACC1_RND 0.
    gyro_noise_x_rad_s=_AP_GYRO_SIGMA, gyro_noise_y_rad_s=_AP_GYRO_SIGMA, gyro_noise_z_rad_s=_AP_GYRO_SIGMA,
    # SIM_GPS.cpp GPSParms::var_info (SIM_GPS1_*): HZ 5, LAG_MS 100 (SITL.cpp var_gps: "2 was GPS_LAG_MS",
    # "7 was GPS_HZ"; GPS::interpolate_data interpolates its 5 Hz history, here the truth is delayed exactly).
    # NOISE 0 (an altitude sine wave anyway) and VERR 0: the SITL GPS has no position or velocity noise, and
    # neither has this preset.
    gps_rate_hz=5.0, gps_delay_s=0.100,
    # SITL_Airspeed.cpp AirspeedParm RND 2.0 (SIM_ARSPD_RND) applied in sitl_airspeed.cpp as
    # sqrt(|ratio (q + noise * rand_float())|): uniform +-2 Pa, sigma 2 / sqrt(3) = 1.15 Pa. Rate: AP_Vehicle.cpp
    # scheduler, AP_Airspeed::update at 10 Hz.
    airspeed_rate_hz=10.0, pitot_noise_pa=2.0 * _UNIFORM_TO_SIGMA,
    # SITL_Baro.cpp BaroParm RND 0.2 m (SIM_BARO_RND), applied in AP_Baro_SITL::_timer as sim_alt += noise *
    # rand_float() every 10 ms: uniform +-0.2 m, sigma 0.115 m, 100 Hz.
    baro_rate_hz=100.0, baro_noise_m=0.2 * _UNIFORM_TO_SIGMA,
    **ESTIMATE_FILL_IN,
)

PRESETS: dict[str, SensorConfig] = {
    "none": SensorConfig(truth=True),  # today's flights: the law reads the true state
    "px4_sih": PX4_SIH,
    "px4_gazebo": PX4_GAZEBO,
    "ardupilot_sitl": ARDUPILOT_SITL,
}


# ---------------------------------------------------------------------------------------------------------------
# The models
# ---------------------------------------------------------------------------------------------------------------

_STREAMS = ("gyro", "gps", "airspeed", "baro", "attitude", "heading", "wind")  # one Generator each, in this order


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


class Sensors:
    """The sensor layer of one flight: `measure(true_state, wind)` once per guidance step of dt_s returns what the
    autopilot knows. Seeded: the same config, seed and inputs give bit-identical measurements."""

    def __init__(self, config: SensorConfig, seed: int, dt_s: float):
        if not 0.0 < dt_s < math.inf:
            raise InputError("sensors.dt_s", f"the guidance step must be > 0, got {dt_s}")
        self.config = config
        self.seed = seed
        self.dt_s = dt_s
        self.gps_delay_steps = int(round(config.gps_delay_s / dt_s))
        self._needs_reset = True

    def reset(self, true_state: ReducedState, wind_ned_mps: tuple[float, float, float]) -> None:
        """Start a flight at true_state: new turn-on biases and estimator errors (from the seed), clocks that sample
        at the next measure(), and a GPS delay queue filled with true_state."""
        c, dt = self.config, self.dt_s
        self._needs_reset = False
        if c.truth:
            return
        self._step = 0
        self._rand = {name: _UnitNormals(s) for name, s in zip(_STREAMS, np.random.SeedSequence(self.seed).spawn(
            len(_STREAMS)), strict=True)}
        gyro, gps, att, hdg, wind = (self._rand[k].draw for k in ("gyro", "gps", "attitude", "heading", "wind"))

        self._gyro_bias = [c.gyro_bias_turn_on_rad_s * gyro() for _ in range(3)]

        self._clocks = {name: _Clock(rate, dt) for name, rate in (
            ("gps", c.gps_rate_hz), ("airspeed", c.airspeed_rate_hz), ("baro", c.baro_rate_hz),
            ("alpha", c.alpha_rate_hz))}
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
        self._baro_h = 0.0
        self._alpha_beta = (0.0, 0.0)

    def measure(self, true_state: ReducedState, wind_ned_mps: tuple[float, float, float]) -> ReducedState:
        """What the autopilot knows at this guidance step (the true state itself for preset none)."""
        c, s = self.config, true_state
        if c.truth:
            return s
        if self._needs_reset:
            self.reset(s, wind_ned_mps)
        k, dt, clocks, rand = self._step, self.dt_s, self._clocks, self._rand

        # GPS: the truth of gps_delay_steps ago, with its errors, at its rate
        self._gps_queue.append((s.x_m, s.y_m, *true_velocity_ned_mps(s)))
        if clocks["gps"].due(k):
            gps = rand["gps"].draw
            x, y, vn, ve, vd = self._gps_queue[0]
            ex, ey = (e.step(gps()) for e in self._gps_pos_error)
            evn, eve, evd = (e.step(gps()) for e in self._gps_vel_error)
            self._gps_xy = (x + ex, y + ey)
            self._gps_vel = (vn + evn, ve + eve, vd + evd)

        # pitot: q = rho V^2 / 2 + noise; V from q, negative q clipped to 0
        if clocks["airspeed"].due(k):
            rho = c.air_density_kg_m3
            q_pa = 0.5 * rho * s.v_mps * s.v_mps + c.pitot_noise_pa * rand["airspeed"].draw()
            self._airspeed = math.sqrt(2.0 * max(q_pa, 0.0) / rho)

        if clocks["baro"].due(k):
            self._baro_h = s.h_m + c.baro_noise_m * rand["baro"].draw()

        # gyro: truth + bias (random walk) + white noise, every step
        gyro = rand["gyro"].draw
        walk = c.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(dt)
        bias = self._gyro_bias
        for i in range(3):
            bias[i] += walk * gyro()
        p = s.p_rad_s + bias[0] + c.gyro_noise_x_rad_s * gyro()
        q = s.q_rad_s + bias[1] + c.gyro_noise_y_rad_s * gyro()
        r = s.r_rad_s + bias[2] + c.gyro_noise_z_rad_s * gyro()

        # estimates: truth + slow Markov error + white noise, every step
        att, hdg, wind_rand = rand["attitude"].draw, rand["heading"].draw, rand["wind"].draw
        phi = s.phi_rad + self._attitude_error[0].step(att()) + c.attitude_noise_rad * att()
        theta = s.theta_rad + self._attitude_error[1].step(att()) + c.attitude_noise_rad * att()
        psi = s.psi_rad + self._heading_error.step(hdg()) + c.heading_noise_rad * hdg()
        wind_est = (wind_ned_mps[0] + self._wind_error[0].step(wind_rand()),
                    wind_ned_mps[1] + self._wind_error[1].step(wind_rand()), 0.0)  # horizontal, as an EKF's

        # ArduPlane's alpha and beta from the GPS velocity, the wind estimate and the attitude estimate, <= 20 Hz
        if clocks["alpha"].due(k):
            self._alpha_beta = ardupilot_alpha_beta(self._gps_vel, wind_est, phi, theta, psi,
                                                    c.alpha_min_airspeed_mps)
        alpha, beta = self._alpha_beta

        # flight-path angle, course and ground speed from the GPS velocity; course in the truth's branch
        vn, ve, vd = self._gps_vel
        ground_speed = math.hypot(vn, ve)
        course = s.course_rad + _wrap_pi(math.atan2(ve, vn) - s.course_rad)

        self._step = k + 1
        return ReducedState(
            t_s=s.t_s, v_mps=self._airspeed, gamma_rad=math.atan2(-vd, ground_speed), theta_rad=theta, q_rad_s=q,
            alpha_rad=alpha, x_m=self._gps_xy[0], y_m=self._gps_xy[1], h_m=self._baro_h, psi_rad=psi,
            course_rad=course, ground_speed_mps=ground_speed, phi_rad=phi, beta_rad=beta, p_rad_s=p, r_rad_s=r,
            thrust_n=s.thrust_n, accel_x_mps2=s.accel_x_mps2)
