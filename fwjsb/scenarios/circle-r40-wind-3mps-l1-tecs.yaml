name: circle-r40-wind-3mps-l1-tecs
description: |
  ArduPlane's L1 + TECS (retuned, docs/laws.md) on circle-r40-wind-3mps: a 40 m circle in a 3 m/s west wind.
  Bounds from what it flies (0.235 m RMS, 0.42 m max) with the library's margin; the paper's law flies 0.255 m.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
environment: {wind: {speed_mps: 3, from_deg: 270}}
controller: {law: l1_tecs, tuning: retuned}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.35, cross_track_max_m: 0.7, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
