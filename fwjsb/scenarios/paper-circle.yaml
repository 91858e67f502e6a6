name: paper-circle
description: |
  The paper's circle (R = 20 m, gamma_d = 1 deg) flown by the JSBSim 3 kg airplane in practical mode, from
  the paper's position and heading (x0 = 10, y0 = -5, psi0 = 0) but trimmed in level flight at 13 m/s
  (the paper's V0 = 1 m/s is far below the stall speed of 8.5 m/s).
plant: jsbsim
duration_s: 60
rate_hz: 120
initial:
  x_m: 10
  y_m: -5
  altitude_m: 100
  airspeed_mps: 13
  heading_deg: 0
  trimmed: true
  s0_m: 0
references:
  gamma_deg: 1
path:
  type: circle
  centre_m: [0, 0]
  radius_m: 20
controller:
  mode: practical
expect:
  after_s: 30
  max:                          # measured 0.32 / 0.57 m (the issue's bounds: 1.2 / 1.5)
    cross_track_rms_m: 0.5
    cross_track_max_m: 0.8
    bank_saturation_fraction: 0.05
  min:
    stall_margin_min: 1.2
