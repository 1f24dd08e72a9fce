"""The fast path's validity rules: a design beyond them is flagged, and its error there is real.

The designs are rows of benchmarks/validity_table.py's random table (seed 10) on F_id4; each
premise is checked against the compiled reference (a fraction of a second a design).
"""
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from vibroopt.data import data_path
from vibroopt.physics import metrics
from vibroopt.physics.drag import DragCurve, scale_branches
from vibroopt.simulate import steady
from vibroopt.simulate.design import Design, concat_designs
from vibroopt.simulate.reference import simulate_reference

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from accuracy import BAR, errors  # noqa: E402

F4 = DragCurve.from_csv(data_path("fid4"))


def row(vessel_mass, added, rotor_mass, radius, delta_deg, n_split, e, psi_deg, rpm, up, hold, down, shape,
        forward, backward):
    return Design(vessel_mass=vessel_mass, added_mass_coeff=added, rotor_mass=rotor_mass, radius=radius,
                  phase_delta=np.deg2rad(delta_deg), n_split=n_split, eccentricity=e, gear_phase=np.deg2rad(psi_deg),
                  speed=rpm * np.pi / 30, ramp_up=up, steady=hold, ramp_down=down, ramp_shape=shape,
                  drag=scale_branches(F4, forward, backward))


#: row 9633: a 105 kg drive at 408 rpm creeping at 0.8 mm/s (0.2 mm/s in the window)
NEAR_REST = (1981.26, 0.3194, 104.769, 0.01284, 239.687, 3, 0.01594, 119.189, 408.429, 6.9124, 1.7629, 2.0382,
             "cosine", 2.2133, 2.0154)
#: row 136: 2400 rpm on a 2.2 t hull, at 1.3 m/s in the window against 2.7 m/s steady
UNSETTLED = (2207.88, 0.07017, 174.532, 0.083211, 107.333, 18, 0.52484, 81.4987, 2401.34, 0.53215, 2.38266, 2.80824,
             "cosine", 0.54959, 3.38357)
#: row 9322: 833 rpm on a 378 kg hull, settled in the window (lambda T = 0.15, ramps of 15 turns)
QUICK_HULL = (378.384, 0.18949, 107.855, 0.077775, 351.141, 23, 0.44397, 62.3100, 832.889, 1.1031, 2.10597, 1.15100,
              "cosine", 1.82596, 1.70049)


def fast_and_error(d):
    fast = steady.evaluate(d)
    ref = pd.DataFrame([simulate_reference(d.row(i), engine="compiled").metrics for i in range(d.n)])
    return fast, errors(fast, ref, d)


def codes(cell):
    return cell.split(";")


def test_unsettled_window_near_rest_is_flagged():
    # the gap (0.6 mm/s) is under the old 1 mm/s floor, yet the window's eta is off by > 1e-3
    fast, err = fast_and_error(row(*NEAR_REST))
    r = fast.iloc[0]
    gap = abs(r["speed_mean_m_s"] - r["steady_speed_mean_m_s"])
    assert gap < 1e-3 and gap > metrics.WINDOW_STEADY_TOL * abs(r["steady_speed_mean_m_s"])
    assert err["eta_paper"].iloc[0] > BAR
    assert "window_not_steady" in codes(r["warnings"])


def test_unsettled_run_has_its_distance_off():
    # a run that never settles: the averaged transient's bias is set at the steady orbit, so
    # the distance (not only the window) misses the bar; window_not_steady says so
    fast, err = fast_and_error(row(*UNSETTLED))
    assert err["distance_m"].iloc[0] > BAR
    assert "window_not_steady" in codes(fast["warnings"].iloc[0])
    assert "beyond_validated_range" not in codes(fast["warnings"].iloc[0])


def test_hull_settling_within_a_few_turns_is_beyond_the_validated_range():
    # lambda T = 0.15: the drag removes 15 % of a speed change in one crank turn, while the
    # averaged transient holds P over the turn. The same drive on an 8x heavier hull
    # (lambda T = 0.005) is within the validated range and meets the bar.
    quick = row(*QUICK_HULL)
    both = concat_designs([quick, quick.replace(vessel_mass=np.array([3000.0]))])
    fast, err = fast_and_error(both)
    quick_codes, slow_codes = (codes(c) for c in fast["warnings"])
    # settled in the window and ramps of 15 turns: only the hull's rate puts it beyond
    assert "window_not_steady" not in quick_codes
    assert min(quick.ramp_up[0], quick.ramp_down[0]) > steady.RAMP_TURNS_VALIDATED * quick.period[0]
    assert err["distance_m"].iloc[0] > BAR
    assert "beyond_validated_range" in quick_codes
    assert "beyond_validated_range" not in slow_codes
    assert err["distance_m"].iloc[1] < BAR
