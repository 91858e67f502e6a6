# expect: aircraft: unknown aircraft 'c172x'
name: bad
aircraft: c172x
path: {type: circle}
