# expect: duration_s: must be <= 7200
name: bad
duration_s: 1.0e300
path: {type: circle}
