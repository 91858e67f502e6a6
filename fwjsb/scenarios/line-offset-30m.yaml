name: line-offset-30m
description: |
  Practical mode on JSBSim: a straight line (north) joined from 30 m east of it, flying west (a 90 deg heading error).
plant: jsbsim
duration_s: 60
initial: {x_m: 0, y_m: 30, altitude_m: 100, airspeed_mps: 13, heading_deg: -90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: line, start_m: [0, 0], heading_deg: 0, length_m: 2000}
controller: {mode: practical}
expect:
  after_s: 12
  max: {settling_time_s: 8, cross_track_rms_m: 0.25, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
