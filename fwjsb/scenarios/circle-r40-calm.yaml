name: circle-r40-calm
description: |
  Practical mode on JSBSim: a 40 m circle in calm air, from 10 m outside it, holding 100 m.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
controller: {mode: practical}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.1, cross_track_max_m: 0.25, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
