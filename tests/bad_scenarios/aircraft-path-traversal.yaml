# expect: aircraft: unknown aircraft '../../etc/passwd'
name: bad
aircraft: ../../etc/passwd
path: {type: circle}
