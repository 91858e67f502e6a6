"""The sensor presets: the figures of the autopilots' own simulators, each with the file and the parameter or function
it comes from (PX4/PX4-Autopilot, PX4/PX4-SITL_gazebo-classic, ArduPilot/ardupilot, as stored in 2025-2026), and the
version of the source it follows where versions differ. Per-sample figures are at the source's own sample rate (the
sensor models convert them: fwjsb/sensors/models.py). Read the sources before changing a number.

Every preset flies the navigation filter (`estimator: ekf`, fwjsb/sensors/ekf.py) unless a scenario asks for the
fill-in (`sensors.estimator: fill_in`): the attitude and heading as the truth plus fwjsb's made-up error below, the
position and velocity as the raw GPS fields. The fill-in is judgement, not a source; it stays for cheap sweeps.
"""

from __future__ import annotations

import math

from fwjsb.sensors.models import G_MPS2, RHO_SL_KG_M3, SensorConfig

# No source simulates an estimator's error: these are fwjsb's fill-in for a healthy EKF on a small airplane, the
# same for every preset (roll/pitch within about a degree, heading within a few degrees, errors that wander over
# tens of seconds). The wind estimate is the truth (no error) in every preset. Only the fill-in estimator reads them.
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


# PX4 SIH as SITL (docs: SENS_EN_GPSSIM/BAROSIM/ARSPDSIM/MAGSIM 1): simulator_sih/sih.cpp makes the IMU, the
# sensor_*_sim modules the GPS, barometer, magnetometer and pitot. The IMU follows the sih.cpp versions whose flying
# branch is active (`if (_T_B.longerThan(FLT_EPSILON))`, later `velocity.norm() > 0.1f`); a later version disables
# it (`if (false && ...)`) and flies with the ground branch's 0.01 rad/s and 0.1 m/s^2.
_PX4_GPS_PERIOD_S = 0.125  # sensor_gps_sim/SensorGpsSim.cpp init(): ScheduleOnInterval(125_ms), "8 Hz"
PX4_SIH = SensorConfig(
    # sih.cpp Sih::reconstruct_sensors_signals: gyro = _w_B + noiseGauss3f(0.14f, 0.07f, 0.03f), per IMU sample;
    # no gyro bias there (0, as the source). Accelerometer: accel = specific_force_B + noiseGauss3f(0.5f, 1.7f,
    # 1.4f) m/s^2, no bias. Both per IMU sample: "update IMU every iteration" of the lockstep loop, whose period is
    # 1e6 / min(IMU_GYRO_RATEMAX 400, IMU_INTEG_RATE 200) us: 200 Hz.
    imu_rate_hz=200.0,
    gyro_noise_x_rad_s=0.14, gyro_noise_y_rad_s=0.07, gyro_noise_z_rad_s=0.03,
    accel_noise_x_mps2=0.5, accel_noise_y_mps2=1.7, accel_noise_z_mps2=1.4,
    # sensor_mag_sim/SensorMagSim.cpp: ScheduleOnInterval(20_ms) "50 Hz"; the WMM field at the position rotated into
    # body axes + noiseGauss3f(0.02f, 0.02f, 0.03f) gauss; SIM_MAG_OFFSET_* 0.
    mag_rate_hz=50.0, mag_noise_x_gauss=0.02, mag_noise_y_gauss=0.02, mag_noise_z_gauss=0.03,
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
    estimator="ekf",
    **ESTIMATE_FILL_IN,
)

# PX4 SITL on Gazebo classic (PX4-SITL_gazebo-classic), the plane model, at the world's step of 4 ms
# (worlds/empty.world: max_step_size 0.004, real_time_update_rate 250) at which the IMU and GPS plugins run. The IMU
# follows the plugin before commit 70683dc (2025-03-06: the ADIS16448's figures; since then an IIM42653's).
_GAZEBO_STEP_S = 0.004
PX4_GAZEBO = SensorConfig(
    # The ADIS16448 figures (include/gazebo_imu_plugin.h kDefaultAdis*, and models/plane/plane.sdf.jinja until
    # commit 70683dc, 2025-03-06): gyroscopeNoiseDensity 3.394e-4 rad/s/sqrt(Hz), per sample at 250 Hz
    # 3.394e-4 / sqrt(0.004) = 5.37e-3 rad/s (gazebo_imu_plugin.cpp addNoise: sigma_g_d = density / sqrt(dt));
    # gyroscopeTurnOnBiasSigma 0.0087 rad/s; gyroscopeRandomWalk 3.8785e-5 rad/s^2/sqrt(Hz), a Markov bias with
    # gyroscopeBiasCorrelationTime 1000 s, here a pure random walk (over a 300 s flight the walk's variance is 1.33
    # times the Markov bias's).
    # Accelerometer: 0.004 m/s^2/sqrt(Hz), walk 0.006, turn-on 0.196 m/s^2. Since 70683dc the defaults are an
    # IIM42653's (gyro 8.73e-4 rad/s/sqrt(Hz) = 0.0138 rad/s per sample, no bias, no walk). The accelerometer's
    # bias is a Markov process of 300 s correlation, here a random walk, as the gyro's.
    imu_rate_hz=1.0 / _GAZEBO_STEP_S,
    gyro_noise_x_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S), gyro_noise_y_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S),
    gyro_noise_z_rad_s=3.394e-4 / math.sqrt(_GAZEBO_STEP_S),
    gyro_bias_turn_on_rad_s=0.0087, gyro_bias_walk_rad_s_sqrt_s=3.8785e-5,
    accel_noise_x_mps2=4.0e-3 / math.sqrt(_GAZEBO_STEP_S), accel_noise_y_mps2=4.0e-3 / math.sqrt(_GAZEBO_STEP_S),
    accel_noise_z_mps2=4.0e-3 / math.sqrt(_GAZEBO_STEP_S),
    accel_bias_turn_on_mps2=0.196, accel_bias_walk_mps2_sqrt_s=6.0e-3,
    # gazebo_magnetometer_plugin.cpp/.h (and models/plane's sdf): pubRate 100 Hz behind a strict `dt > 1 / pub_rate`
    # gate on the 4 ms step, so a sample every 12 ms (83.3 Hz); noiseDensity 4e-4 gauss/sqrt(Hz), per sample
    # density / sqrt(dt) = 3.65e-3 gauss; its bias (randomWalk 6.4e-6, correlation 600 s) is left out. The field:
    # the WMM at the position (the filter knows it, as EKF2 reads the same tables).
    mag_rate_hz=1.0 / 0.012, mag_noise_x_gauss=4.0e-4 / math.sqrt(0.012), mag_noise_y_gauss=4.0e-4 / math.sqrt(0.012),
    mag_noise_z_gauss=4.0e-4 / math.sqrt(0.012),
    # gazebo_gps_plugin.cpp/.h with models/gps/gps.sdf: update_rate 5 Hz (kDefaultUpdateRate 5), gps_delay_ 0.12 s
    # (a delay buffer, quantised here to dt). Position: gps_bias += gpsXYRandomWalk sqrt(dt) w dt - gps_bias /
    # gps_corellation_time_ at every 4 ms world step, with gps_corellation_time_ = 60 "s" used as a count of steps:
    # a Markov error with a = 59/60 per step (tau 0.238 s) and b = 2.0 * sqrt(0.004) * 0.004 = 5.06e-4 m, sigma
    # 2.78e-3 m; the white part gpsXYNoiseDensity 2e-4 sqrt(dt) = 1.3e-5 m is dropped. Velocity: white,
    # gpsVXYNoiseDensity 0.2 * sqrt(dt) = 0.0126 m/s, gpsVZNoiseDensity 0.4 * sqrt(dt) = 0.0253 m/s (the plugin
    # multiplies its "density" by sqrt(dt), so the per-sample figure is far below 0.2).
    # The rate: the plugin publishes when `current - last > 1 / update_rate`, a strict gate on the 4 ms step; the
    # issue's audit of the plugin (an open upstream issue) found that it publishes every other 200 ms: 2.5 Hz.
    gps_rate_hz=2.5, gps_delay_s=0.12,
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
    estimator="ekf",
    **ESTIMATE_FILL_IN,
)

# ArduPilot SITL (libraries/SITL and the SITL backends), default parameters.
_UNIFORM_TO_SIGMA = 1.0 / math.sqrt(3.0)  # rand_float() is uniform in [-1, 1] (AP_Math): std 1/sqrt(3)
_AP_GYRO_SIGMA = math.radians(0.04) * _UNIFORM_TO_SIGMA
_ARSPD_RATIO = 1.99  # SITL.cpp AirspeedParm RATIO (SIM_ARSPD_RATIO)
ARDUPILOT_SITL = SensorConfig(
    # AP_InertialSensor_SITL.cpp generate_gyro(): p += radians(0.04f) * rand_float() ("minimum gyro noise is less
    # than 1 bit") plus radians(SIM_GYR1_RND) * throttle with motors on, SIM_GYR1_RND default 0 (SITL.cpp
    # var_ins): sigma = radians(0.04) / sqrt(3) = 4.0e-4 rad/s on each axis. SIM_GYR1_BIAS 0. Not modelled: the
    # gyro drift SIM_DRIFT_SPEED 0.05 deg/s per minute over SIM_DRIFT_TIME 5 min (SITL.cpp), a deterministic
    # ramp the EKF's gyro-bias states remove. Accelerometer (generate_accel): accel_noise = 0.01f times rand_float()
    # per axis, sigma 0.01 / sqrt(3); SIM_ACC1_RND 0 (it scales the vibration model only). Both per sample of the
    # SITL IMU, INS_SITL_SENSOR_A 1000 Hz.
    imu_rate_hz=1000.0,
    gyro_noise_x_rad_s=_AP_GYRO_SIGMA, gyro_noise_y_rad_s=_AP_GYRO_SIGMA, gyro_noise_z_rad_s=_AP_GYRO_SIGMA,
    accel_noise_x_mps2=0.01 * _UNIFORM_TO_SIGMA, accel_noise_y_mps2=0.01 * _UNIFORM_TO_SIGMA,
    accel_noise_z_mps2=0.01 * _UNIFORM_TO_SIGMA,
    # AP_Compass_SITL.cpp: a sample every 10 ms (100 Hz), + rand_vec3f() * SIM_MAG_RND milli-gauss, SIM_MAG_RND 0
    # (SITL.cpp): no noise; the field from AP_Declination's tables (SIM_Aircraft.cpp update_mag_field_bf).
    mag_rate_hz=100.0,
    # SIM_GPS.cpp GPSParms::var_info (SIM_GPS1_*): HZ 5, LAG_MS 100 (SITL.cpp var_gps: "2 was GPS_LAG_MS",
    # "7 was GPS_HZ"; GPS::interpolate_data interpolates its 5 Hz history, here the truth is delayed exactly).
    # NOISE 0 (an altitude sine wave anyway) and VERR 0: the SITL GPS has no position or velocity noise, and
    # neither has this preset.
    gps_rate_hz=5.0, gps_delay_s=0.100,
    # SITL_Airspeed.cpp AirspeedParm RND 2.0 (SIM_ARSPD_RND) applied in sitl_airspeed.cpp as
    # sqrt(|ratio (V^2 / ratio + noise * rand_float())|), SIM_ARSPD_RATIO 1.99: V^2 gets ratio x the uniform +-2 Pa,
    # which is what a dynamic-pressure noise of ratio rho / 2 x (2 / sqrt(3)) = 1.41 Pa gives (V^2 = 2 q / rho).
    # AP_Airspeed::read then low-passes the pressure, filtered = 0.7 filtered + 0.3 new, before anything reads it.
    # Rate: AP_Vehicle.cpp scheduler, AP_Airspeed::update at 10 Hz.
    airspeed_rate_hz=10.0, pitot_noise_pa=_ARSPD_RATIO * RHO_SL_KG_M3 / 2.0 * 2.0 * _UNIFORM_TO_SIGMA,
    airspeed_filter_weight=0.3,
    # SITL_Baro.cpp BaroParm RND 0.2 m (SIM_BARO_RND), applied in AP_Baro_SITL::_timer as sim_alt += noise *
    # rand_float() every 10 ms: uniform +-0.2 m, sigma 0.115 m, 100 Hz.
    baro_rate_hz=100.0, baro_noise_m=0.2 * _UNIFORM_TO_SIGMA,
    estimator="ekf",
    **ESTIMATE_FILL_IN,
)

PRESETS: dict[str, SensorConfig] = {
    "none": SensorConfig(truth=True),  # today's flights: the law reads the true state
    "px4_sih": PX4_SIH,
    "px4_gazebo": PX4_GAZEBO,
    "ardupilot_sitl": ARDUPILOT_SITL,
}


