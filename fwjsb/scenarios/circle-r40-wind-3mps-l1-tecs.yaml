name: circle-r40-wind-3mps-l1-tecs
description: |
  ArduPlane's L1 + TECS (retuned, docs/laws.md) loitering on circle-r40-wind-3mps: a 40 m circle in a 3 m/s west
  wind. It flies 0.23 m RMS (0.42 m max), most of it a steady offset outside the circle (mean -0.20 m), L1's loiter
  lag: NAVL1_LIM_BANK at the 45 deg bank limit has AP_L1_Control::loiter_radius keep the 40 m (at ArduPlane's
  default 0 it scales it by EAS2TAS^2 to 40.39 m at 100 m, and the flight is 0.60 m RMS, 0.80 m max). Bounds from
  the 0.23 m flight with the library's margin (about 1.5x); the paper's law flies 0.255 m.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
environment: {wind: {speed_mps: 3, from_deg: 270}}
controller: {law: l1_tecs, tuning: retuned}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.35, cross_track_max_m: 0.65, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
