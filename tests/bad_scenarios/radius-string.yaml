# expect: path.radius_m: must be a number
name: bad
path: {type: circle, radius_m: twenty}
