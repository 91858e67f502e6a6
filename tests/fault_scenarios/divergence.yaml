# 30 m from the line with the divergence bound at 10 m.
name: divergence
duration_s: 30
initial: {x_m: 0, y_m: 30, heading_deg: 90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: line}
controller: {mode: practical}
faults: {max_cross_track_m: 10}
expect: {fault: path_divergence}
