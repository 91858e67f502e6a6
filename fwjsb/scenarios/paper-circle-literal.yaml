name: paper-circle-literal
description: |
  paper-circle with the law exactly as printed (paper mode, the paper's gains, exact sign) on the JSBSim
  airplane: a regression test of a negative result. On the realistic airframe the airspeed runs away to 27 m/s
  at full throttle and the bank is pinned at its limit, 22 m cross-track RMS, but it stays airborne for the 120 s;
  with the paper's I_y (paper-circle-literal-paper-inertia) it flies into the ground at 64 s.
plant: jsbsim
duration_s: 120
rate_hz: 120
initial: {x_m: 10, y_m: -5, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, trimmed: true, s0_m: 0}
references: {gamma_deg: 1}
path: {type: circle, centre_m: [0, 0], radius_m: 20}
controller:
  mode: paper
  elevator: tau
expect:                 # what really happens, kept as a regression test of a negative result
  after_s: 0
  fault: null
  min:
    cross_track_rms_m: 10
    airspeed_rms_mps: 5
    bank_saturation_fraction: 0.9
