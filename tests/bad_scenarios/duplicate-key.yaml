# expect: duration_s: duplicate key (first at line 3)
name: dup
duration_s: 10
path: {type: circle}
duration_s: 20
