# Phase 2 of the paper's two-phase design method (Muscia 2016, section 3.3): "optimize the
# shape of the stern so as to obtain by the fluid dynamic simulations the same F_id(y)".
#   vibroopt match-stern configs/match-stern-13m.yaml      (a few seconds)
#
# The design sections below are the phase-1 machine and its target curve: target_02 of
# `vibroopt ideal-drag configs/ideal-drag-13m.yaml` (its targets/target_02.yaml, the
# second-slowest design of the epsilon-constraint front, copied; the table is shipped as
# src/vibroopt/data/sterns/ideal_target_13m.csv). Rerunning phase 1 and pointing
# drag.table at another targets/target_NN.csv (with its machine) matches sterns to that
# target instead.
#
# The candidate sterns are ILLUSTRATIVE (src/vibroopt/data/sterns/README.md): a made-up
# stern family built on the standard-method resistance of the shipped tables, 24 on the
# paper's 17-point grid ("CFD") and 6 on a 0.5 m/s grid ("towing tank"), with their
# geometry parameters; they stand in for CFD or towing-tank results of real sterns.
vessel:
  mass: 7000              # kg, m_A
  added_mass_coeff: 0.0
rotor:
  mass: 500               # kg
  radius: 0.1             # m
  phase_delta: 0          # deg
  n_split: 20
gear:
  eccentricity: 0.6       # - (phase 1's target_02)
  phase: 180              # deg
drive:
  speed_rpm: 1057.2381    # rpm (phase 1's target_02)
  ramp_up_s: 10
  steady_s: 20
  ramp_down_s: 10
  ramp_shape: linear
window:
  start_s: 20.0
  end_s: 20.1
drag:
  table: sterns/ideal_target_13m.csv    # the target curve (shipped data)
bearing:
  dynamic_load_rating_N: 540000
  static_load_rating_N: 600000
  limiting_speed_rpm: 3200

match_stern:
  candidates: sterns/candidates.csv     # one row per stern: id, drag table, geometry
  id_column: stern
  table_column: table
  geometry: [transom_immersion, cavity_depth_m, cavity_pitch_m]
  velocity_range_m_s: [-8, 8]           # where curves are compared (the candidates' tables)
  grid_step_m_s: 0.25
  grid_policy: resample                 # tables on another grid are resampled (or: reject)
  weighting: dissipated_power           # mismatch weighted where the target's hull dissipates power
  surrogate:
    energy: 0.9999                      # principal curves kept: 99.99 % of the variance
    kernel: thin_plate_spline
    smoothing: 0.0
  starts: 8                             # least-squares starts: the best-matching candidates + the box centre
  nodes: 192                            # phase nodes of the target's steady orbit (the weights)
  transient: true                       # also simulate the drive profile (distance_m)
