name: paper-sec4-reduced-disturbed
description: |
  paper-sec4-reduced with the paper's disturbance on psi: a sinusoid of amplitude 20 (rad/s, on the heading
  rate; k_omega = 20.25 just dominates it) and frequency 0.5 rad/s.
plant: reduced
duration_s: 60
rate_hz: 1000
initial: {x_m: 10, y_m: -5, airspeed_mps: 1, heading_deg: 0, gamma_deg: 8, pitch_deg: 8, trimmed: false, s0_m: 0}
references: {gamma_deg: 1}
path: {type: circle, centre_m: [0, 0], radius_m: 20}
controller: {mode: paper, sign: exact}
environment:
  psi_disturbance_amplitude: 20
  psi_disturbance_frequency_rad_s: 0.5
expect:
  after_s: 20
  max:
    cross_track_max_m: 0.1
