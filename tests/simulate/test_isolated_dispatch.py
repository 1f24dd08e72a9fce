"""Design.isolator: the simulators dispatch to the isolated model when it is set, and only then."""
import numpy as np
import pandas as pd

from vibroopt.physics.drag import DragCurve
from vibroopt.simulate import isolated, isolated_reference, reference, steady
from vibroopt.simulate.design import Design
from vibroopt.simulate.isolated_design import Isolator

V = np.linspace(-8, 8, 17)
CURVE = DragCurve(V, np.where(V < 0, 1000.0, 250.0) * V * np.abs(V) + 20.0 * V)
SHORT = dict(ramp_up=0.2, steady=0.2, ramp_down=0.2, ramp_shape="cosine")


def designs(n=3, **kw):
    base = dict(vessel_mass=np.linspace(6000, 8000, n), rotor_mass=500.0, radius=0.1,
                eccentricity=np.linspace(0.0, 0.4, n), gear_phase=np.pi, speed=3000 * np.pi / 30, drag=CURVE, **SHORT)
    base.update(kw)
    return Design(**base)


def test_rigid_path_never_touches_the_isolated_model(monkeypatch):
    plain = steady.evaluate(designs(), transient=True)

    def refuse(*a, **k):
        raise AssertionError("rigid design sent to the isolated model")

    monkeypatch.setattr(isolated, "evaluate", refuse)
    monkeypatch.setattr(isolated_reference, "simulate_isolated_reference", refuse)
    # isolator=None explicitly, and through take/replace: the same numbers, bit for bit
    again = steady.evaluate(designs(isolator=None).take([0, 1, 2]).replace(radius=0.1), transient=True)
    pd.testing.assert_frame_equal(plain, again, check_exact=True)
    r = reference.simulate_reference(designs(1, isolator=None))
    assert r.status == "ok" and "mount_force_peak_N" not in r.metrics


def test_isolated_design_dispatches_to_the_isolated_model():
    mount = Isolator([1e7, 2e8, 1e9], [2e4, 2e4, 0.0], 500.0)
    d = designs(isolator=mount)
    direct = isolated.evaluate(designs(), mount, transient=True)
    pd.testing.assert_frame_equal(steady.evaluate(d, transient=True), direct, check_exact=True)
    assert {"mount_force_peak_N", "stroke_amplitude_m", "mount_ringing_at_window"} <= set(direct.columns)
    one = d.row(1)
    r = reference.simulate_reference(one)
    direct_ref = isolated_reference.simulate_isolated_reference(designs().row(1), mount.row(1))
    np.testing.assert_equal(r.metrics, direct_ref.metrics)  # NaN (no rating life) equal to NaN
    assert r.metrics["mount_force_peak_N"] > 0


def test_ringing_mount_is_not_ok():
    # a light mount (zeta ~ 1e-4) passing its resonance on a 0.2 s ramp rings at the window
    mount = Isolator(2e7, 5.0, 500.0)
    f = steady.evaluate(designs(1, eccentricity=0.0, isolator=mount), transient=True)
    assert f["mount_ringing_at_window"][0] > isolated.RINGING_MAX
    assert f["status"][0] == isolated.RINGING and isolated.RINGING in f["warnings"][0]
    # its steady state is still there
    assert np.isfinite(f["steady_eta_effective"][0])
    assert steady.evaluate(designs(1, eccentricity=0.0, isolator=mount), transient=False)["status"][0] == "ok"
