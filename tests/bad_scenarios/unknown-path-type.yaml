# expect: path.type: must be one of
name: bad
path: {type: spiral}
