# Phase 1 of the paper's two-phase design method (Muscia 2016, section 3.3): find the drag
# curve F_id(v) that maximises efficiency and speed, before any stern is shaped.
#   vibroopt ideal-drag configs/ideal-drag-13m.yaml      (under two minutes on 2 cores)
#
# The paper's 13 m boat with m_A = 7000 kg (its F_id4 cases), m = 500 kg, r = 0.1 m, the
# 10/20/10 s profile. The forward branch is the semi-empirical one of F_id4 ... F_id7
# (fid4.csv, a reconstruction: src/vibroopt/data/README.md) and stays as it is; the
# backward branch is searched between the mirrored forward branch and the physical cap of
# the optimiser issue (a hollow hemisphere's C_D = 1.42 on the hull's immersed midship
# section, plus the hull's own resistance), as a C2 cubic spline of the "cap fraction"
# through 8 knots (docs/design-workflow.md).
#
# Objectives are steady-state metrics, so the fast steady-only path applies:
#   steady_eta_effective   eta_E = F_id(ydot_m) ydot_m / P_mav of the converged motion
#   steady_speed_mean_m_s  ydot_m of the converged motion
# Why the machine is free: with the machine fixed, more backward drag raises both the speed
# and eta_E, so the cap itself is the whole "front" (a single curve). The trade-off between
# eta_E and speed comes from how hard the machine shakes the hull: the drive speed and the
# gear eccentricity are free. Why a stern budget: a stern cannot be a hollow hemisphere at
# every speed; cap_fraction_mean_max = 0.5 asks for at most half of the way from the
# mirrored forward branch to the cap on average, so each design has to spend its backward
# drag at the speeds where its hull really goes astern.
# hull: adds the conventional side: the twin propellers' eta_D(v) (B-series on Holtrop 1984,
# vibroopt propeller) over the fronts and beside every target's eta_E. The fronts' own forward
# branch stays fid4.csv (not Holtrop): the summary says so, with both resistances at the knee.
vessel:
  mass: 7000              # kg, m_A
  added_mass_coeff: 0.0
rotor:
  mass: 500               # kg, each of the two masses (m)
  radius: 0.1             # m
  phase_delta: 0          # deg
  n_split: 20
gear:
  eccentricity: 0.5       # - (free below)
  phase: 180              # deg
drive:
  speed_rpm: 3000         # rpm (free below)
  ramp_up_s: 10
  steady_s: 20
  ramp_down_s: 10
  ramp_shape: linear
window:
  start_s: 20.0
  end_s: 20.1
drag:
  table: fid4.csv         # forward branch kept; the backward branch is the search's
hull: hull-13m.yaml       # the propeller baseline beside the fronts (propeller.csv): beside this config, else shipped
bearing:
  dynamic_load_rating_N: 540000
  static_load_rating_N: 600000
  limiting_speed_rpm: 3200

ideal_drag:
  objectives:
    - {metric: steady_eta_effective, sense: max}     # maximised by IPOPT
    - {metric: steady_speed_mean_m_s, sense: max}    # the epsilon constraint: >= each target
  machine:                                           # free machine parameters (config units)
    drive.speed_rpm: {low: 1000, high: 3000}
    gear.eccentricity: {low: 0.2, high: 0.6}
  backward:
    knot_speeds_m_s: [0.5, 1, 2, 3, 4, 6, 8, 12]     # |v| of the 8 cap-fraction control values
    lower: mirrored_forward                          # F(v) >= -F_forward(|v|) going astern
    cap: {drag_coefficient: 1.42, area_m2: 1.364, density_kg_m3: 1025.9, add_forward_resistance: true}
    extend_to_m_s: 20                                # the curve is defined for |v| <= 20 m/s
    table_step_m_s: 0.1                              # tabulation for the simulators and the exports
    cap_fraction_mean_max: 0.5                       # the stern budget
  constraints:
    engine_power_max_kW: 400                         # the boat's two engines (paper Table 1)
  nsga2:
    population: 48
    generations: 40
    seed: 1
  refine:
    targets: 12                                      # epsilon targets over the NSGA-II front's speeds
    nodes: 96                                        # phase nodes per crank turn (as simulate.steady)
    max_iter: 300
    tol: 1.0e-8
  verify: knee_and_extremes                          # re-simulated with the reference integrator
