# NSGA-II design search on the paper's 13 m boat (Muscia 2016), the paper's own problem:
# "a multiobjective ... optimization problem where the two main objective functions could be
# the propulsive efficiency and the distance covered by the vessel, both to be maximized"
# (section 3.2), i.e. eta (Eq. 5, vibroopt's eta_paper, on the 20.0-20.1 s window) and y_40s
# (distance_m after the 40 s profile of Fig. 16). No machine limits: the paper set none.
#
# Fixed, as the paper: m = 500 kg, r = 0.1 m, 3000 rpm, the 10/20/10 s profile, n_p = 20.
# Free: the mass ratio m_A/m over the paper's range (m_A 5000-11000 kg), the gear
# eccentricity e and phase psi (not published by the paper), the crank phase Delta, and the
# backward branch of the drag curve: the paper's F_id3/F_id7 idea, a multiplier of the
# mirrored forward branch that falls with |v| through five knots, capped by the drag a bluff
# body of the hull's immersed section can make (search.backward_drag.cap; docs/optimisation.md).
# The forward branch is Holtrop's (1984) resistance of the hull (configs/hull-13m.yaml), the
# cited method the propeller baseline runs on too, so that the front's eta_E and the
# propellers' eta_D share one resistance (docs/propulsion.md: the hull is outside the
# method's L/B and B/T ranges, flagged in the summary). Until 2026-12-15 it was the
# semi-empirical reconstruction of F_id4-F_id7 (fid4.csv, src/vibroopt/data/README.md).
vessel:
  mass: 7000              # kg, m_A (free: search.variables.mass_ratio)
  added_mass_coeff: 0.0   # -, the paper ignores added mass
rotor:
  mass: 500               # kg, each of the two masses (m)
  radius: 0.1             # m
  phase_delta: 0          # deg (free)
  n_split: 20             # -, 1000 kg split into 20 x 50 kg (paper Fig. 18)
gear:
  eccentricity: 0.5       # - (free)
  phase: 180              # deg (free)
drive:
  speed_rpm: 3000
  ramp_up_s: 10
  steady_s: 20
  ramp_down_s: 10
  ramp_shape: linear
window:
  start_s: 20.0           # the paper's window, 5 periods at 50 Hz
  end_s: 20.1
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
    mass_ratio: {low: 10, high: 22}           # m_A/m: m_A = 5000 ... 11000 kg (paper Table 2)
    gear.eccentricity: {low: 0.0, high: 0.5}  # -; 0.5: crank speed 1/3 ... 3 x omega_m (paper Figs. 6, 17)
    gear.phase: {low: 90, high: 270}          # deg; (90, 270) moves the boat forward (spec 2)
    rotor.phase_delta: {low: 0, high: 180}    # deg; the model says Delta only weakens the forcing
    drag.backward_knots:                      # backward multiplier of the mirrored forward branch
      speeds_m_s: [0.5, 1, 2, 4, 8]           # knots; m(|v|) linear between, constant beyond
      low: 1                                  # at least the mirrored forward drag
      high: 25                                # above what the cap allows anywhere: the cap decides
  backward_drag:
    base: mirrored_forward
    grid_step_m_s: 0.25
    cap:                                      # |F(v)| <= 1/2 rho C_D A v^2 + hull resistance
      drag_coefficient: 1.42                  # hollow hemisphere facing the flow (Hoerner 1965)
      area_m2: 1.364                          # immersed midship section A_X (data/README.md)
      density_kg_m3: 1025.9                   # sea water, 15 degC (ITTC 2011)
      add_forward_resistance: true            # + friction and waves: the forward branch at |v|
  objectives:
    - {metric: eta_paper, sense: max}         # the paper's eta on the 20.0-20.1 s window
    - {metric: distance_m, sense: max}        # the paper's y_40s
  constraints: {}                             # the paper's problem has none (see the engineering config)
  decision:
    pseudo_weights: [0.5, 0.5]
    verify_extremes: true
  compare_paper_table3: true                  # overlay and compare the paper's 14 designs

algorithm:
  name: nsga2
  population: 80
  generations: 40
  seed: 1
