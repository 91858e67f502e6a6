# expect: YAML syntax error
name: bad
path: {type: circle, radius_m: 20
