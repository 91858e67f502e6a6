name: paper-sec4-reduced
description: |
  The paper's Sec. IV on its own point-mass model (eq. 1-2): m = 3 kg, I_y = 1, the paper's gains,
  x0 = 10, y0 = -5, psi0 = 0, gamma0 = theta0 = 8 deg, V0 = 1 m/s, a circle of radius 20, 60 s, exact sign.
  1 kHz: the exact-sign law is a continuous-time result; sampled at 120 Hz its switching alone leaves ~0.2 m.
plant: reduced
duration_s: 60
rate_hz: 1000
initial:
  x_m: 10
  y_m: -5
  airspeed_mps: 1
  heading_deg: 0
  gamma_deg: 8
  pitch_deg: 8
  trimmed: false
  s0_m: 0
references:
  airspeed_mps: null      # the paper's V_d = sqrt(m g / (C_L c)), C_L at best L/D
  gamma_deg: 1
path:
  type: circle
  centre_m: [0, 0]
  radius_m: 20
controller:
  mode: paper
  sign: exact
expect:
  after_s: 20
  max:
    cross_track_max_m: 0.05
    along_track_max_m: 0.05
    lyapunov_max_rise_fraction: 1.0e-4
