name: paper-sec4-reduced-literal-vd
description: |
  paper-sec4-reduced with the paper's V_d formula read literally (C_L = 0.96: V_d = 9.13 m/s on uav3kg). On the
  paper's own point-mass model the airspeed overshoots V_d by 1 % at 0.12 s; from then on u1 < 0 and T = |u|
  grows with the error (v~' = +k_v v~): the airspeed runs away past 35 m/s by 0.25 s. A regression test of a
  negative result: the law as printed is stable only while v approaches v_d from below.
plant: reduced
duration_s: 60
rate_hz: 1000
initial: {x_m: 10, y_m: -5, airspeed_mps: 1, heading_deg: 0, gamma_deg: 8, pitch_deg: 8, trimmed: false, s0_m: 0}
references: {gamma_deg: 1, cl_design: 0.96}
path: {type: circle, centre_m: [0, 0], radius_m: 20}
controller: {mode: paper, sign: exact}
expect:
  after_s: 0
  fault: overspeed
  max: {sim_time_s: 0.5}    # it runs away within half a second
