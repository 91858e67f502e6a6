# expect: duration_s: must be a finite number
name: bad
duration_s: .inf
path: {type: circle}
