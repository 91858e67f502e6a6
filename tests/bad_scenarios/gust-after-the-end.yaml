# expect: line 6: environment.gust.start_s: 90 s is at or after the end of the flight (duration_s 60 s)
name: bad
path: {type: circle}
environment:
  gust:
    start_s: 90
    amplitude_mps: 3
    from_deg: 270
    length_s: 2
