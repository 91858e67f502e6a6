# expect: duration_s: must be a number
name: bad
duration_s: true
path: {type: circle}
