# expect: nested deeper than 20 levels (through aliases
name: loop
references: &r
  gamma_deg: 1
  self: *r
path: {type: circle}
