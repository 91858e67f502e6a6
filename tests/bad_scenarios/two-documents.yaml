# expect: a second YAML document
name: one
path: {type: circle}
---
name: two
