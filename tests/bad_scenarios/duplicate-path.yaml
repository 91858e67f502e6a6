# expect: path: duplicate key (first at line 3)
name: dup
path:
  type: circle
path:
  type: line
