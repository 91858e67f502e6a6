# expect: recorded rows; at most 1,000,000
name: bomb
plant: reduced
rate_hz: 10000
duration_s: 2000
path: {type: circle}
