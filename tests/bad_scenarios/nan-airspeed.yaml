# expect: initial.airspeed_mps: must be a finite number
name: bad
initial: {airspeed_mps: .nan}
path: {type: circle}
