# Asks for 17 m/s with the overspeed bound at 15 m/s.
name: overspeed
duration_s: 30
initial: {x_m: 0, y_m: 0, s0_m: null}
references: {airspeed_mps: 17, gamma_deg: 0, altitude_hold_m: 100}
path: {type: line}
controller: {mode: practical}
faults: {overspeed_mps: 15}
expect: {fault: overspeed}
