name: paper-circle-literal-paper-inertia
description: |
  paper-circle-literal on the airplane with the paper's I_y = 1 kg m^2 (aircraft_variant: paper_inertia): the
  literal law's airspeed runaway and pinned bank end in ground contact at 64 s.
aircraft_variant: paper_inertia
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
  fault: ground_contact
  min:
    cross_track_rms_m: 10
    airspeed_rms_mps: 5
    bank_saturation_fraction: 0.9
