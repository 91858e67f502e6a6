# expect: YAML syntax error
name: bad
initial:
	x_m: 3
