# expect: path.points_m[2]: coincides with points_m[1]
name: wp
path: {type: waypoints, points_m: [[0, 0], [300, 0], [300, 0], [300, 300]]}
