name: figure-eight-px4-sih
description: |
  figure-eight flown on what an autopilot measures: the sensors and estimates of PX4 SIH's (fwjsb/sensors/presets.py:
  IMU at 200 Hz, gyro 0.14/0.07/0.03 rad/s and accelerometer 0.5/1.7/1.4 m/s^2 per sample, magnetometer 0.02 gauss at
  50 Hz, GPS 8 Hz with 2.5 cm Markov error, pitot 1 Pa at 8 Hz, baro 0.08 m), read through the navigation filter
  (fwjsb/sensors/ekf.py), for the law and its inner loops, instead of the true state. Measured: cross-track RMS 0.236
  m, max 0.609 m, airspeed RMS 0.0299 m/s. The base's bounds hold with these sensors.
plant: jsbsim
duration_s: 120
initial: {x_m: -10, y_m: 0, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: figure_eight, centre_m: [0, 0], half_length_m: 200, heading_deg: 0}
controller: {mode: practical}
sensors: {preset: px4_sih}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.4, cross_track_max_m: 0.8, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
