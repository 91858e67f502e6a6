# expect: initial.airspeed: unknown key (did you mean airspeed_mps?)
name: bad
initial: {airspeed: 13}
path: {type: circle}
