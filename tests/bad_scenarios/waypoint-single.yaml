# expect: path.points_m: must have at least 2 items
name: bad
path: {type: waypoints, points_m: [[0, 0]]}
