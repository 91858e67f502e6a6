# expect: path.radius_m: must be > 0
name: bad
path: {type: circle, radius_m: -3}
