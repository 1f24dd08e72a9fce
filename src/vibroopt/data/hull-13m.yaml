# Shipped copy of configs/hull-13m.yaml: a config anywhere may say hull: hull-13m.yaml (found beside
# the config first, then here). Keep the two identical.
# The paper's 13 m boat (Muscia 2016, Table 1) as the conventional side sees it: hull
# particulars for the resistance methods and the propeller baseline (vibroopt.propulsion).
# Given by the paper: L_wl, B_wl, draught 1.2 m, mass 11,000 kg, "semi-displacement", two
# engines and two propellers, 20 kn cruising. Everything else is OUR ESTIMATE, reasoned below.
#
# The draught. V = 11,000 / 1025.9 = 10.72 m^3 = C_P C_M L B T. Round-bilge semi-displacement
# series have C_P 0.63-0.70 and canoe-body C_M 0.55-0.75 (NPL series parent, Bailey 1976:
# C_B 0.397, C_P 0.693, C_M 0.565; Series 64: C_P 0.63), i.e. C_B 0.35-0.52 and, on this
# L and B, T = 0.46-0.68 m. A canoe body of 0.8-1.0 m would need C_B 0.24-0.30 (C_M
# 0.37-0.46 at C_P 0.65), below every such series, or 15-18 t at ordinary coefficients.
# So 11,000 kg floats on a canoe body of about 0.60 m, and the paper's 1.2 m is read as the
# overall draught of a twin-screw motor boat: canoe body plus the screws, skeg and rudders
# below it (its CFD's 1.0 m is then not the canoe body either; the paper does not say).
# Consequences, stated in docs/propulsion.md: B/T = 5.75 is outside Holtrop's 2.1-4.0 and
# van Oortmerssen's 1.9-4.0, and L/B = 3.80 stays below Holtrop's 3.9: that is the hull.
hull:
  length_waterline_m: 13.10      # paper, Table 1
  breadth_waterline_m: 3.45      # paper, Table 1
  draught_m: 0.60                # canoe body (see above); the paper's 1.2 m is overall. Estimate.
  # paper's 11,000 kg / 1025.9 kg/m^3 (optional key: without it, vessel.mass / density)
  displacement_m3: 10.72
  # C_P 0.65: round-bilge semi-displacement hulls sit at C_P 0.63-0.70 (Series 64 0.63, NPL
  # parent 0.693). Assumption.
  prismatic_coeff: 0.65
  # C_M 0.61, so that C_P C_M L B T = 0.65 * 0.61 * 13.1 * 3.45 * 0.60 = 10.75 m^3 (the
  # displacement within 0.3 %): C_B 0.397, the NPL parent's; C_M near its 0.565. Derived.
  midship_coeff: 0.61
  # C_WP 0.78: transom-stern semi-displacement waterplane (full aft). Assumption.
  waterplane_coeff: 0.78
  # lcb 6.5 % of L aft of midships: the NPL round-bilge series parent (Bailey 1976,
  # LCB -6.4 %). Assumption; it sets the planing method's LCG (see planing:).
  lcb_percent: -6.5
  # Immersed transom at rest: 0.6 of the midship section A_X = C_M B T = 1.26 m^2. Assumption.
  transom_area_m2: 0.75
  bulb_area_m2: 0.0              # no bulb
  bulb_centre_m: 0.0
  # S 35 m^2: S / V^(2/3) ~ 7.2 for round-bilge semi-displacement forms gives 35.0; Holtrop
  # and Mennen's regression gives 34.3 on these coefficients (B/T outside its data),
  # Denny-Mumford 1.7 L T + V/T 31.2 (made for ships, low for a wide shallow hull). Estimate.
  wetted_area_m2: 35.0
  # Twin shafts, brackets and rudders: 2.5 m^2 with 1 + k2 = 2.0 (Holtrop & Mennen 1982:
  # rudders 1.5-2.0, shafts 2.0-4.0, brackets 3.0; an area-weighted guess). Assumption.
  appendage_area_m2: 2.5
  appendage_factor: 2.0
  stern_shape: normal            # Holtrop's C_stern 0; round bilge, transom stern
# For savitsky_1964 (the 20 kn cruise), beyond hull: (not part of the issue's hull keys).
planing:
  chine_beam_m: 3.1              # bilge-tangent beam ~ 0.9 B_wl. Assumption.
  deadrise_deg: 15.0             # moderate-V bottom of a semi-displacement motor boat. Assumption.
  lcg_from_transom_m: 5.70       # = LCB at rest: 6.55 m (midships) - 0.065 * 13.1 m
  vcg_m: 0.9                     # above the canoe body's keel, ~0.3 m above the waterline. Assumption.
  shaft_angle_deg: 0.0           # thrust along the keel through the CG (Savitsky's simple case)
  thrust_offset_m: 0.0
# Twin B-series screws, 4 blades, A_E/A_0 0.55 (a common choice for fast twin-screw craft;
# cavitation not checked). D 0.55 m: below the canoe body the overall draught leaves
# 1.2 - 0.6 = 0.6 m, i.e. D <= 0.6 / 1.1 = 0.55 m with a tip clearance of 0.1 D to the hull;
# 13 m twin-screw motor boats of 2 x 200-250 kW carry 21-23 in (0.53-0.58 m) screws.
# Given, because the baseline's default 0.7 x draught is for a draught that bounds the disc.
propeller:
  blades: 4
  area_ratio: 0.55
  propellers: 2
  diameter_m: 0.55
water:
  density_kg_m3: 1025.9          # sea water 15 degC, 35 g/kg (ITTC 7.5-02-01-03, 2011)
  kinematic_viscosity_m2_s: 1.1883e-6
