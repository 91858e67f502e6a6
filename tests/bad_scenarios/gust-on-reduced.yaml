# expect: line 6: environment.gust: the point-mass plant (eq. model_lateral) has no air mass
name: bad
plant: reduced
path: {type: circle}
environment:
  gust: {amplitude_mps: 3, from_deg: 270, start_s: 5, length_s: 2}
