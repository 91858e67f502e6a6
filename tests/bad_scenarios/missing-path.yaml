# expect: path: missing
name: bad
path: null
