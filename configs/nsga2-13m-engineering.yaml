# NSGA-II design search on the paper's 13 m boat under the machine's limits.
#
# The same boat, drive profile and drag assumptions as configs/nsga2-13m.yaml (the forward
# branch Holtrop's 1984 resistance of configs/hull-13m.yaml), but the
# figures of merit an engineer would use: the effective-power ratio of the converged state
# eta_E = F_id(ydot_m) ydot_m / P_mav (comparable with a propeller's propulsive efficiency;
# spec section 5) against the distance covered in the 40 s profile; and the machine's
# limits as constraints. Crank radius r, drive speed and the bearing split n_p are free too:
# with the paper's bearing (C_0 = 600 kN), m_p = 50 kg, r = 0.1 m and 3000 rpm the static
# safety is only about 1.2 at e = 0 and below 1 from e ~ 0.05, and the rating life is hours,
# so the feasible region is small and lies at lower speed, radius and part mass.
# Limits (reasons in docs/optimisation.md):
#   bearing static safety s_0 >= 1      ISO 76: C_0 is the load of a just-noticeable permanent
#                                       deformation; below 1 the bearing brinells
#   rating life L10h >= 5000 h          intermittently used machinery (bearing makers'
#                                       guideline 4000-8000 h)
#   peak crank speed <= 3200 rpm        the bearing's limiting speed
#   peak motor torque <= 5000 Nm        about 4x the mean torque of a 400 kW engine at 3000 rpm
#   steady input power <= 400 kW        the boat's two engines (paper Table 1), ~2 x 200 kW; the
#                                       exact mean input power steady_power_input_mean_kW
#   time outside the drag table = 0     no design may live on the v|v| extrapolation
#   no static_overload, dynamic_overload or crank_over_limiting_speed warning (the same limits
#                                       as codes; a missing rating life counts as violated)
vessel:
  mass: 7000              # kg, m_A (free: mass_ratio)
  added_mass_coeff: 0.0
rotor:
  mass: 500               # kg, each of the two masses (m)
  radius: 0.1             # m (free)
  phase_delta: 0          # deg (free)
  n_split: 20             # - (free)
gear:
  eccentricity: 0.3       # - (free)
  phase: 180              # deg (free)
drive:
  speed_rpm: 3000         # rpm (free)
  ramp_up_s: 10
  steady_s: 20
  ramp_down_s: 10
  ramp_shape: linear
# no window: section: each design's window is five of its own periods from mid-hold
drag:
  table: fid4.csv         # the backward range and a valid curve only: both branches are replaced
  forward:                # v > 0: Holtrop (1984) on hull-13m; fine below 1 m/s, where the
    method: holtrop_1984  # interpolation between 0 and fid4's 1 m/s would overstate R 2.6x at 0.3 m/s
    velocity_m_s: [0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1, 1.25, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 7, 8]
hull: hull-13m.yaml       # the conventional side (vibroopt resistance / propeller): beside this config, else shipped
bearing:                  # SKF C 2137 CARB toroidal roller bearing (paper Fig. 19)
  dynamic_load_rating_N: 540000
  static_load_rating_N: 600000
  limiting_speed_rpm: 3200

search:
  variables:
    mass_ratio: {low: 10, high: 22}           # m_A = 5000 ... 11000 kg
    gear.eccentricity: {low: 0.0, high: 0.5}  # 0.5 already triples the crank speed at its peak
    gear.phase: {low: 90, high: 270}          # deg
    rotor.phase_delta: {low: 0, high: 180}    # deg
    rotor.radius: {low: 0.02, high: 0.15}     # m
    drive.speed_rpm: {low: 300, high: 3200}   # rpm
    rotor.n_split: {low: 2, high: 40}         # -, parts of m_p = 2m/n_p (rounded)
    drag.backward_knots:
      speeds_m_s: [0.5, 1, 2, 4, 8]
      low: 1
      high: 25
  backward_drag:
    base: mirrored_forward
    grid_step_m_s: 0.25
    cap: {drag_coefficient: 1.42, area_m2: 1.364, density_kg_m3: 1025.9, add_forward_resistance: true}
  objectives:
    - {metric: steady_eta_effective, sense: max}
    - {metric: distance_m, sense: max}
  constraints:
    bearing_static_safety_min: 1.0
    bearing_life_min_h: 5000
    crank_speed_within_bearing_limit: true
    motor_torque_peak_max_Nm: 5000
    engine_power_max_kW: 400
    time_outside_data_frac_max: 0.0
    # and none of the warnings that mean the machine breaks (docs/model.md, warnings)
    forbid_warnings: [static_overload, dynamic_overload, crank_over_limiting_speed]
  decision:
    pseudo_weights: [0.5, 0.5]
    verify_extremes: true
  compare_paper_table3: true

algorithm:
  name: nsga2
  population: 80
  generations: 60
  seed: 1
