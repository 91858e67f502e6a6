# 4 m/s is far below the stall speed: JSBSim cannot trim there.
name: trim
duration_s: 10
initial: {airspeed_mps: 4}
path: {type: line}
expect: {fault: trim_failure}
