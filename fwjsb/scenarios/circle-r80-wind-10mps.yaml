name: circle-r80-wind-10mps
description: |
  Practical mode on JSBSim: an 80 m circle in a 10.3 m/s wind blowing east, 0.8 of the 12.87 m/s design airspeed
  (upwind the ground speed falls to ~2.6 m/s). The paper's law holds its airspeed V_d and its path; the autopilots
  fly its twin circle-r80-wind-10mps-npfg-tecs. Bounds from what it flies with the library's margin.
plant: jsbsim
duration_s: 180
initial: {x_m: 0, y_m: -90, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 80}
environment: {wind_ned_mps: [0, 10.3, 0]}
controller: {mode: practical}
expect:
  after_s: 60
  max: {cross_track_rms_m: 1.0, cross_track_max_m: 3.0, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50, path_speed_mps: 4}
