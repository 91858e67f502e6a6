name: circle-r120-wind-15mps-npfg-tecs
description: |
  PX4's NPFG + TECS (retuned) on a 120 m circle in a 15 m/s wind blowing east, above the 12.87 m/s design airspeed:
  at the design airspeed no heading makes headway upwind. NPFG's bearing becomes infeasible there (feasibility
  down to 0) and its minimum ground speed raises the airspeed setpoint to 20 m/s (5 m/s over the ground into the
  wind), which TECS reaches at the 1 m/s^2 slew. Bounds from what it flies with the library's margin
  (docs/laws.md, the wind study).
plant: jsbsim
duration_s: 180
initial: {x_m: 0, y_m: -130, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 120}
environment: {wind_ned_mps: [0, 15, 0]}
controller: {law: npfg_tecs, tuning: retuned}
expect:
  after_s: 60
  max: {cross_track_rms_m: 1.2, cross_track_max_m: 5.0, bank_saturation_fraction: 0.05, altitude_rms_m: 2.0}
  min: {stall_margin_min: 1.2, altitude_min_m: 50, path_speed_mps: 5}
