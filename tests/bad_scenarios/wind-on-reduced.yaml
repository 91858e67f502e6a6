# expect: environment.wind_ned_mps: the point-mass plant (eq. model_lateral) has no air mass
name: bad
plant: reduced
path: {type: circle}
environment: {wind_ned_mps: [0, 3, 0]}
