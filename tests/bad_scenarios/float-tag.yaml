# expect: 'abc' is not a valid float
name: tag
duration_s: !!float abc
path: {type: circle}
