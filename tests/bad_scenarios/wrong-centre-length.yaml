# expect: path.centre_m: must be a list of 2 items
name: bad
path: {type: circle, centre_m: [1, 2, 3]}
