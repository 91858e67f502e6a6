# expect: name: must be 1-64 letters
name: "my flight; rm -rf /"
path: {type: circle}
