# expect: rate_hz: JSBSim runs at most 2000 Hz
name: bad
rate_hz: 5000
path: {type: circle}
