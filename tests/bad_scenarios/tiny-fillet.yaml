# expect: path.fillet_radius_m: must be >= 1
name: fillet
path: {type: waypoints, fillet_radius_m: 1.0e-9}
