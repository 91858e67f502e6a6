# A -15 deg flight path from 15 m: into the ground.
name: ground
duration_s: 30
initial: {altitude_m: 15, s0_m: null}
references: {gamma_deg: -15}
path: {type: line}
controller: {mode: practical}
expect: {fault: ground_contact}
