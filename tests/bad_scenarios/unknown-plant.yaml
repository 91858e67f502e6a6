# expect: plant: must be one of jsbsim, reduced
name: bad
plant: xplane
path: {type: circle}
