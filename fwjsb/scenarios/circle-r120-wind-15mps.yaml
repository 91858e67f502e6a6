name: circle-r120-wind-15mps
description: |
  Practical mode on JSBSim: a 120 m circle in a 15 m/s wind blowing east, above the 12.87 m/s design airspeed, so
  at that airspeed no heading makes headway upwind. The bounds are what NPFG flies here (its twin
  circle-r120-wind-15mps-npfg-tecs: it raises the airspeed to 20 m/s into the wind) and the paper's law misses them.
plant: jsbsim
duration_s: 180
initial: {x_m: 0, y_m: -130, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, centre_m: [0, 0], radius_m: 120}
environment: {wind_ned_mps: [0, 15, 0]}
controller: {mode: practical}
expect:
  after_s: 60
  max: {cross_track_rms_m: 1.2, cross_track_max_m: 5.0, bank_saturation_fraction: 0.05, altitude_rms_m: 2.0}
  min: {stall_margin_min: 1.2, altitude_min_m: 50, path_speed_mps: 5}
  known_miss: |
    The paper's law holds its airspeed at V_d (12.87 m/s), below the 15 m/s wind: it is blown off the circle
    (cross-track 256 m RMS, path speed 0.09 m/s). The law has no wind input and no airspeed
    adaptation; NPFG raises the airspeed to keep 5 m/s over the ground and flies 0.76 m RMS.
