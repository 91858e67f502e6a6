# expect: path.radius_m: must be >= 1
name: bad
path: {type: circle, radius_m: -3}
