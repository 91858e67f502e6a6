# expect: path: waypoints: need at least two points
name: bad
path: {type: waypoints, points_m: [[0, 0]]}
