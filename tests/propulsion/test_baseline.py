"""Twin-screw interaction, the propeller baseline, the astern bluff body and the method registry."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from vibroopt import propulsion as pr
from vibroopt.propulsion import bseries, interaction
from vibroopt.propulsion.baseline import advance_ratio_for_loading

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def boat():
    cfg = yaml.safe_load((ROOT / "configs" / "hull-13m.yaml").read_text(encoding="utf-8"))
    return (pr.Hull(**cfg["hull"]), pr.Water(**cfg["water"]), pr.Planing(**cfg["planing"]),
            cfg["propeller"])


def test_twin_screw_regressions_by_hand():
    """HM82 twin screw, C_B 0.6, C_V 0.003, D 6 m, B 32 m, T 10 m, C_P 0.62, lcb -1 %, P/D 1."""
    k = 6.0 / np.sqrt(320.0)
    assert interaction.wake_fraction_twin(0.6, 0.003, 6.0, 32.0, 10.0) == pytest.approx(0.1857 + 0.018 - 0.23 * k)
    assert interaction.thrust_deduction_twin(0.6, 6.0, 32.0, 10.0) == pytest.approx(0.195 - 0.1885 * k)
    assert interaction.relative_rotative_twin(0.62, -1.0, 1.0) == pytest.approx(0.9737 + 0.111 * 0.6425 - 0.06325)
    assert interaction.hull_efficiency(0.1, 0.2) == pytest.approx(0.9 / 0.8)


def test_baseline_meets_the_thrust_and_power_identity(boat):
    hull, water, planing, prop = boat
    v = np.array([2.0, 4.0, 6.0, 10.3])
    b = pr.propeller(hull, water, v, method="holtrop_1984", **prop)
    r = pr.resistance("holtrop_1984", hull, water, v)["total_N"]
    # P_D = R V / eta_D, thrust per screw R / (2 (1 - t))
    np.testing.assert_allclose(b.power_delivered_kW * 1e3, r * v / b.eta_D, rtol=1e-12)
    np.testing.assert_allclose(b.thrust_N, r / (2.0 * (1.0 - b.thrust_deduction)), rtol=1e-12)
    # the chosen J delivers that thrust: K_T rho n^2 D^4 = T
    n = b.rpm / 60.0
    kt, _ = bseries.open_water(b.advance_ratio, b.pitch_ratio, prop["area_ratio"], prop["blades"])
    np.testing.assert_allclose(kt * water.density_kg_m3 * n ** 2 * b.diameter_m ** 4, b.thrust_N, rtol=1e-6)
    assert b.diameter_m == pytest.approx(prop["diameter_m"])
    # without a given diameter, the draught rule D = 0.7 T
    rest = {k: x for k, x in prop.items() if k != "diameter_m"}
    default = pr.propeller(hull, water, v[:1], method="holtrop_1984", **rest)
    assert default.diameter_m == pytest.approx(0.7 * hull.draught_m)
    assert np.all((b.eta_D > 0.4) & (b.eta_D < 0.85))
    assert np.all(b.eta_open_water < bseries.ideal_efficiency(kt, b.advance_ratio))
    assert list(b.table()) == [*pr.PROPELLER_COLUMNS, "valid"]


def test_baseline_picks_the_best_pitch_ratio(boat):
    hull, water, _, prop = boat
    b = pr.propeller(hull, water, [5.0], method="holtrop_1984", **prop)
    loading = b.thrust_N[0] / (water.density_kg_m3 * b.diameter_m ** 2 * (5.0 * (1 - b.wake_fraction[0])) ** 2)
    for pd in (0.6, 0.9, 1.2):
        j = advance_ratio_for_loading(loading, pd, prop["area_ratio"], prop["blades"])
        kt, kq = bseries.open_water(j, pd, prop["area_ratio"], prop["blades"])
        assert bseries.efficiency(j, kt, kq) <= b.eta_open_water[0] + 1e-12


def test_propeller_at_interpolates_without_extrapolating(boat):
    hull, water, planing, prop = boat
    b = pr.propeller(hull, water, np.linspace(8.0, 10.3, 6), method="savitsky_1964", planing=planing, **prop)
    assert b.valid[-1] and not b.valid[0]
    eta, power, valid = pr.propeller_at(b, [8.2, 10.3, 12.0])
    assert np.isfinite(eta[:2]).all() and np.isnan(eta[2]) and np.isnan(power[2])
    assert valid.tolist() == [False, True, False]
    assert eta[1] == b.eta_D[-1] and power[1] == b.power_delivered_kW[-1]
    mid = 0.5 * (b.speed_m_s[0] + b.speed_m_s[1])
    assert pr.propeller_at(b, mid)[0] == pytest.approx(0.5 * (b.eta_D[0] + b.eta_D[1]))


def test_resistance_registry_columns_and_errors(boat):
    hull, water, planing, _ = boat
    for name in pr.METHODS:
        r = pr.resistance(name, hull, water, [0.0, 3.0, 6.0], planing)
        assert tuple(r) == pr.COLUMNS, name
        assert r["total_N"][0] == 0.0
        parts = (r["form_factor"] * r["friction_N"] + r["wave_N"] + r["transom_N"] + r["bulb_N"]
                 + r["appendage_N"] + r["correlation_N"])
        np.testing.assert_allclose(parts, r["total_N"], rtol=1e-12, err_msg=name)
    with pytest.raises(ValueError, match="unknown resistance method"):
        pr.resistance("compton", hull, water, [1.0])
    with pytest.raises(ValueError, match="planing"):
        pr.resistance("savitsky_1964", hull, water, [1.0])


def test_astern_band_brackets_the_central_value(boat):
    hull, water, _, _ = boat
    a = pr.resistance_astern(hull, water, [1.0, 4.0, 8.0])
    assert np.all(a["low_N"] < a["central_N"]) and np.all(a["central_N"] < a["high_N"])
    q = 0.5 * water.density_kg_m3 * hull.midship_area_m2 * np.array([1.0, 16.0, 64.0])
    np.testing.assert_allclose(a["central_N"] - a["friction_N"] - a["wave_N"], 0.8 * q)
    ahead = pr.resistance("holtrop_1984", hull, water, [1.0, 4.0, 8.0])["total_N"]
    assert np.all(a["central_N"] > ahead)


def test_hull_needs_a_displacement_and_a_known_stern():
    h = pr.Hull(13.1, 3.45, 1.2)
    with pytest.raises(ValueError, match="displacement_m3"):
        _ = h.volume_m3
    assert h.with_mass(11000.0, pr.Water()).volume_m3 == pytest.approx(11000.0 / 1025.9)
    with pytest.raises(ValueError, match="stern_shape"):
        pr.Hull(13.1, 3.45, 1.2, stern_shape="W")
