# A 20 m circle needs ~40 deg of bank; the attitude bound is set at 20 deg.
name: loss-of-control
duration_s: 30
initial: {x_m: 0, y_m: -20, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 20}
controller: {mode: practical}
faults: {max_bank_deg: 20}
expect: {fault: loss_of_control}
