name: circle-r40-calm-ardupilot-sitl
description: |
  circle-r40-calm flown on what an autopilot measures: the sensors and estimates of ArduPilot SITL's
  (fwjsb/sensors/presets.py: IMU at 1 kHz, GPS 5 Hz, 100 ms late, pitot 2 Pa uniform on V^2 / 1.99 at 10 Hz and
  low-passed, baro 0.2 m uniform), read through the navigation filter (fwjsb/sensors/ekf.py), for the law and its
  inner loops, instead of the true state. Measured: cross-track RMS 0.0346 m, max 0.107 m, airspeed RMS 0.029 m/s. The
  base's bounds hold with these sensors.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
controller: {mode: practical}
sensors: {preset: ardupilot_sitl}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.1, cross_track_max_m: 0.25, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
