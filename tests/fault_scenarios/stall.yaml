# Asks for 6 m/s (stall speed 8.5) with alpha_d allowed to 40 deg: the wing stalls.
name: stall
duration_s: 30
initial: {x_m: 0, y_m: 0, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {airspeed_mps: 6, gamma_deg: 0, altitude_hold_m: 100}
path: {type: line}
controller: {mode: practical}
limits: {alpha_max_deg: 40}
expect: {fault: stall}
