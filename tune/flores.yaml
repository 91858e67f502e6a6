# The fair comparison's tune file for flores (tools/fair_comparison.py; docs/tuning.md): the same training set, held-out
# set, budget and cost for every law; only the law, its controller block and its gains differ.
law: flores
controller: {mode: practical}
gains: [k_v, k_gamma, k_s, psi_a_deg, k_delta_per_m]  # not k_omega: the practical mode's heading_gain replaces it
train:
  - {scenario: circle-r40-calm, set: [duration_s=90]}
  - {scenario: circle-r40-wind-3mps-turbulence-seed1, set: [duration_s=90]}
  - {scenario: line-offset-30m}
  - {scenario: circle-r40-calm-px4-sih, set: [duration_s=90]}
held_out:
  - {scenario: figure-eight, set: [duration_s=120]}
  - {scenario: waypoints}
  - {scenario: circle-r40-wind-6mps, set: [duration_s=90]}
  - {scenario: circle-r40-wind-3mps-turbulence-seed1, set: [duration_s=90, environment.seed=11]}
  - {scenario: circle-r40-wind-3mps-ardupilot-sitl, set: [duration_s=90]}
budget_flights: 160
sampler: tpe
seed: 0
batch: 4
cost: {metric: cross_track_rms_m, fault: 100, bank_saturation: 10, throttle_saturation: 10, effort: 0}
