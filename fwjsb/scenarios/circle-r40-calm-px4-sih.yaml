name: circle-r40-calm-px4-sih
description: |
  circle-r40-calm flown on what an autopilot measures: the sensors and estimates of PX4 SIH's (fwjsb/sensors/models.py: gyro
  white noise 0.14/0.07/0.03 rad/s, GPS 8 Hz with 2.5 cm Markov error, pitot 1 Pa at 8 Hz, baro 0.08 m; the attitude
  estimate 0.5 deg off, slowly), for the law and its inner loops, instead of the true state. Measured: cross-track RMS
  0.209 m, max 0.522 m, airspeed RMS 0.13 m/s. Bounds raised from the base's where the sensors cost more:
  cross_track_rms_m 0.1 -> 0.3 (measured 0.209); cross_track_max_m 0.25 -> 0.7 (measured 0.522).
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
controller: {mode: practical}
sensors: {preset: px4_sih}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.3, cross_track_max_m: 0.7, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
