# expect: is no guidance step
name: zero
duration_s: 0.001
path: {type: circle}
