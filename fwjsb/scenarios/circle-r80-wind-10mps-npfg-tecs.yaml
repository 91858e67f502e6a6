name: circle-r80-wind-10mps-npfg-tecs
description: |
  PX4's NPFG + TECS (retuned) on an 80 m circle in a 10.3 m/s wind blowing east, 0.8 of the 12.87 m/s design
  airspeed: upwind the ground speed would fall to 2.6 m/s, so NPFG's minimum ground speed (FW_GND_SPD_MIN 5 m/s)
  raises the airspeed setpoint (to ~15.3 m/s) there. The bearing stays feasible (PX4's feasibility drops only for a
  wind within AIRSPEED_BUFFER = 1.5 m/s of the airspeed), and the period's bounds (4.2 s and >= 49 s) do not bind
  the retuned 6 s period. Bounds from what it flies with the library's margin (docs/laws.md, the wind study).
plant: jsbsim
duration_s: 180
initial: {x_m: 0, y_m: -90, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 80}
environment: {wind_ned_mps: [0, 10.3, 0]}
controller: {law: npfg_tecs, tuning: retuned}
expect:
  after_s: 60
  max: {cross_track_rms_m: 0.5, cross_track_max_m: 1.5, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50, path_speed_mps: 6}
