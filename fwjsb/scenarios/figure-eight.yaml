name: figure-eight
description: |
  Practical mode on JSBSim: a figure-eight (lemniscate, 400 m long, tightest turn 42 m) in calm air.
plant: jsbsim
duration_s: 120
initial: {x_m: -10, y_m: 0, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: figure_eight, centre_m: [0, 0], half_length_m: 200, heading_deg: 0}
controller: {mode: practical}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.4, cross_track_max_m: 0.8, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
