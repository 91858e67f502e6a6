# expect: line 5: uncertainty.mass_scale: must be <= 2, got 3
name: bad
path: {type: circle}
uncertainty:
  mass_scale: 3
