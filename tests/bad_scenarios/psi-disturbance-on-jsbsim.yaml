# expect: environment.psi_disturbance_amplitude: the paper's heading-rate disturbance acts on the point-mass plant only
name: bad
plant: jsbsim
path: {type: circle}
environment: {psi_disturbance_amplitude: 20}
