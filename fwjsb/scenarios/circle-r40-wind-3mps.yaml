name: circle-r40-wind-3mps
description: |
  circle-r40-calm in a steady 3 m/s wind blowing east (a crosswind on the north and south legs).
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
controller: {mode: practical}
environment: {wind_ned_mps: [0, 3, 0]}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.4, cross_track_max_m: 0.7, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
