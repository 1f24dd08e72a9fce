# NSGA-II design search on the paper's 13 m boat with its drive on vibration isolators
# (docs/isolator.md): configs/nsga2-13m-engineering.yaml (the same boat, profile, drag
# assumptions, with Holtrop's forward branch on the same grid, distance and machine limits)
# with the mount's stiffness and damping free (log-scaled) and two limits of the mount:
#   peak transmitted force <= 500 kN   what the hull's mount seats carry (the rigid drive's
#                                      inertial force m r omega^2 is ~5 MN at 3000 rpm, 0.1 m)
#   stroke amplitude <= 20 mm          a rubber/spring mount's travel
# The efficiency maximised is steady_eta_input = F_id(V) V / <P_in>, the towing power over the
# exact input power (the mount's losses included), and the engine's 400 kW limits <P_in>:
# eta_E = F_id(V) V / P_mav leaves the mount's dissipation out (P_mav is the two bodies'
# Eq. 3) and rewards a mount that burns the input power near a resonance. In the rigid model
# <P_in> = P_mav over a period, so this is the rigid front's steady_eta_effective.
# A design whose mount still rings at the window after passing a resonance on the start-up
# ramp (status mount_ringing: its window and distance are not the run's) counts as failed.
# The rigid search's population and generations, so that the two fronts compare (~35 s on 2
# cores); the picks are not re-simulated (verify: false: the isolated reference takes minutes
# a design on the 40 s profile).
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
  forward:                # v > 0: Holtrop (1984) on hull-13m, as configs/nsga2-13m-engineering.yaml
    method: holtrop_1984
    velocity_m_s: [0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1, 1.25, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 7, 8]
hull: hull-13m.yaml       # the conventional side (vibroopt resistance / propeller): beside this config, else shipped
bearing:                  # SKF C 2137 CARB toroidal roller bearing (paper Fig. 19)
  dynamic_load_rating_N: 540000
  static_load_rating_N: 600000
  limiting_speed_rpm: 3200
isolator:                 # the start point; stiffness and damping are free below
  stiffness_N_m: 2.0e8
  damping_N_s_m: 2.0e4
  device_mass_kg: 500     # the frame carrying the rotors (taken out of m_A)

search:
  variables:
    mass_ratio: {low: 10, high: 22}           # m_A = 5000 ... 11000 kg
    gear.eccentricity: {low: 0.0, high: 0.5}  # 0.5 already triples the crank speed at its peak
    gear.phase: {low: 90, high: 270}          # deg
    rotor.phase_delta: {low: 0, high: 180}    # deg
    rotor.radius: {low: 0.02, high: 0.15}     # m
    drive.speed_rpm: {low: 300, high: 3200}   # rpm
    rotor.n_split: {low: 2, high: 40}         # -, parts of m_p = 2m/n_p (rounded)
    isolator.stiffness_N_m: {low: 1.0e5, high: 1.0e10}   # N/m, log scale: f_n ~ 1.5..460 Hz
    isolator.damping_N_s_m: {low: 1.0e2, high: 1.0e6}    # N s/m, log scale
    drag.backward_knots:
      speeds_m_s: [0.5, 1, 2, 4, 8]
      low: 1
      high: 25
  backward_drag:
    base: mirrored_forward
    grid_step_m_s: 0.25
    cap: {drag_coefficient: 1.42, area_m2: 1.364, density_kg_m3: 1025.9, add_forward_resistance: true}
  objectives:
    - {metric: steady_eta_input, sense: max}    # towing power / exact input power (mount losses in)
    - {metric: distance_m, sense: max}
  constraints:
    bearing_static_safety_min: 1.0
    bearing_life_min_h: 5000
    crank_speed_within_bearing_limit: true
    motor_torque_peak_max_Nm: 5000
    engine_power_max_kW: 400        # on the exact input power <P_in> (P_mav + the mount's losses)
    time_outside_data_frac_max: 0.0
    # and none of the warnings that mean the machine breaks (docs/model.md, warnings)
    forbid_warnings: [static_overload, dynamic_overload, crank_over_limiting_speed]
    mount_force_peak_max_N: 500000
    stroke_amplitude_max_m: 0.02
  decision:
    pseudo_weights: [0.5, 0.5]
    verify_extremes: true
    verify: false
  compare_paper_table3: false

algorithm:
  name: nsga2
  population: 80
  generations: 60
  seed: 1
