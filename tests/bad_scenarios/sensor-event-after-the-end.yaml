# expect: line 8: sensors.events[1].start_s: 75 s is at or after the end of the flight (duration_s 60 s)
name: bad
path: {type: circle}
sensors:
  preset: px4_sih
  events:
    - {kind: gps_outage, start_s: 10, duration_s: 5}
    - {kind: gyro_bias_step, start_s: 75, vector: [0.01, 0, 0]}
