# expect: expect.fault: must be one of
name: bad
expect: {fault: explosion}
path: {type: circle}
