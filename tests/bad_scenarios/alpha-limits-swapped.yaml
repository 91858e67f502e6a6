# expect: limits.alpha_min_deg: must be below limits.alpha_max_deg
name: alpha
limits: {alpha_min_deg: 12, alpha_max_deg: -5}
path: {type: circle}
