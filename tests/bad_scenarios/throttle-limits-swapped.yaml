# expect: limits.throttle_min: must be below limits.throttle_max
name: bad
limits: {throttle_min: 0.9, throttle_max: 0.2}
path: {type: circle}
