name: figure-eight-npfg-tecs
description: |
  PX4's NPFG + PX4's TECS (retuned, docs/laws.md) on the figure-eight in PX4's offboard path following
  (path_mode: offboard, navigatePathTangent): NPFG on the curve's own closest point, tangent and curvature, with its
  curvature feed-forward. Bounds from what it flies (0.147 m RMS, 0.40 m max) with the library's margin. As PX4
  flies the eight in a mission (the default path_mode: legs of <= 1.5 NPFG look-ahead distances, each a straight
  navigateWaypoints leg switched at the acceptance radius, 17.3 m) it is 0.61 m RMS, 1.46 m max; the paper's law
  flies 0.217 m, ArduPlane's L1 (a waypoint mission round the eight) 0.98 m.
plant: jsbsim
duration_s: 120
initial: {x_m: -10, y_m: 0, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: figure_eight, centre_m: [0, 0], half_length_m: 200, heading_deg: 0}
controller: {law: npfg_tecs, tuning: retuned, path_mode: offboard}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.25, cross_track_max_m: 0.6, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
