name: figure-eight-npfg-tecs-mission
description: |
  PX4's NPFG + PX4's TECS (retuned, docs/laws.md) on the figure-eight as PX4 flies it in a mission (path_mode:
  mission, the default): the eight cut into legs of <= 1.5 NPFG look-ahead distances (control/mission_plan.py; 61
  switches in 120 s), each a straight navigateWaypoints leg switched at the Navigator's acceptance radius,
  max(NAV_ACC_RAD, NPFG's switch distance) = 17.3 m. It flies 0.61 m RMS, 1.46 m max, with a 2.7 deg bank weave
  (one pulse per leg; ArduPlane's L1 on the same kind of mission weaves 13.7 deg); the offboard twin
  figure-eight-npfg-tecs flies the curve itself, 0.147 m. Bounds from the 0.61 m flight with the library's margin
  (about 1.5x), the weave bounded too.
plant: jsbsim
duration_s: 120
initial: {x_m: -10, y_m: 0, altitude_m: 100, airspeed_mps: 13, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: figure_eight, centre_m: [0, 0], half_length_m: 200, heading_deg: 0}
controller: {law: npfg_tecs, tuning: retuned, path_mode: mission}
expect:
  after_s: 30
  max: {cross_track_rms_m: 0.9, cross_track_max_m: 2.2, bank_saturation_fraction: 0.05, altitude_rms_m: 0.5,
        bank_weave_deg: 4.0}
  min: {stall_margin_min: 1.2, altitude_min_m: 50}
