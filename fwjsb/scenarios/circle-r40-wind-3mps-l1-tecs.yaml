name: circle-r40-wind-3mps-l1-tecs
description: |
  ArduPlane's L1 + TECS (retuned, docs/laws.md) loitering on circle-r40-wind-3mps: a 40 m circle in a 3 m/s west
  wind. It flies 0.60 m RMS (0.80 m max), almost all of it a steady offset outside the circle (mean -0.59 m): 0.39 m
  is the loiter radius ArduPlane makes of 40 m at 100 m (AP_L1_Control::loiter_radius scales it by EAS2TAS^2,
  40.39 m), the rest L1's loiter lag. Bounds from that with the library's margin; the paper's law flies 0.255 m.
plant: jsbsim
duration_s: 120
initial: {x_m: 0, y_m: -50, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 40}
environment: {wind: {speed_mps: 3, from_deg: 270}}
controller: {law: l1_tecs, tuning: retuned}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.9, cross_track_max_m: 1.2, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
