name: circle-r40-wind-3mps-px4-sih
description: |
  circle-r40-wind-3mps flown on what an autopilot measures: the sensors and estimates of PX4 SIH's
  (fwjsb/sensors/presets.py: IMU at 200 Hz, gyro 0.14/0.07/0.03 rad/s and accelerometer 0.5/1.7/1.4 m/s^2 per sample,
  magnetometer 0.02 gauss at 50 Hz, GPS 8 Hz with 2.5 cm Markov error, pitot 1 Pa at 8 Hz, baro 0.08 m), read through
  the navigation filter (fwjsb/sensors/ekf.py), for the law and its inner loops, instead of the true state. Measured:
  cross-track RMS 0.31 m, max 0.622 m, airspeed RMS 0.0315 m/s. The base's bounds hold with these sensors.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
controller: {mode: practical}
environment: {wind_ned_mps: [0, 3, 0]}
sensors: {preset: px4_sih}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.4, cross_track_max_m: 0.7, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
