# expect: name: missing
plant: jsbsim
