name: waypoints
description: |
  Practical mode on JSBSim: a polyline of four waypoints with 50 m fillets.
plant: jsbsim
duration_s: 90
initial: {x_m: -20, y_m: 10, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: waypoints, points_m: [[0, 0], [300, 0], [300, 300], [600, 300], [600, 900]], fillet_radius_m: 50}
controller: {mode: practical}
expect:
  after_s: 20
  max: {cross_track_rms_m: 0.6, cross_track_max_m: 2.0, bank_saturation_fraction: 0.05}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
