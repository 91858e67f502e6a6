# expect: duraton_s: unknown key (did you mean duration_s?)
name: bad
duraton_s: 60
path: {type: circle}
