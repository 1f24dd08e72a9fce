# Calibrate the unknowns the paper does not publish to its own Table 3 (vibroopt calibrate).
# The design sections are the paper's boat (as configs/paper/*.yaml); each observed case
# (table3-observations.csv) sets its own vessel.mass and drag.table. Free and shared by all
# 14 cases: the gear eccentricity and phase, and one factor on every curve's forward branch
# and one on every backward branch (how far the shipped reconstructions are off the paper's
# unpublished CFD and semi-empirical curves).
vessel:
  mass: 7000
rotor:
  mass: 500
  radius: 0.1
  phase_delta: 0
  n_split: 20
gear:
  eccentricity: 0.5
  phase: 180
drive:
  speed_rpm: 3000
  ramp_up_s: 10
  steady_s: 20
  ramp_down_s: 10
  ramp_shape: linear
window:
  start_s: 20.0
  end_s: 20.1
drag:
  table: fid4.csv
calibration:
  observations: table3-observations.csv
  parameters:                       # [low, high] in config units
    gear.eccentricity: [0.02, 0.9]
    gear.phase: [90, 270]           # deg
    drag.forward_scale: [0.2, 10]
    drag.backward_scale: [0.1, 10]
  metrics: [eta_paper, distance_m, speed_mean_m_s, power_mean_kW]
  starts: 8
  seed: 1
