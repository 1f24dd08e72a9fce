import numpy as np
import pytest

from vibroopt.physics._xp import SCALAR
from vibroopt.physics.drive import drive_duration, drive_motion

W = 314.159


@pytest.mark.parametrize("shape", ["linear", "cosine"])
def test_speed_and_acceleration_are_derivatives(shape):
    up, hold, down = 2.0, 3.0, 1.5
    t = np.linspace(-0.5, 7.5, 160001)
    th, w, a = drive_motion(t, W, up, hold, down, shape)
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(th, dt), w, atol=W * 1e-3)
    inner = (np.abs(t - up) > 1e-3) & (np.abs(t - up - hold) > 1e-3) & (np.abs(t - up - hold - down) > 1e-3) & (np.abs(t) > 1e-3)
    assert np.allclose(np.gradient(w, dt)[inner], a[inner], atol=W * 1e-3)


@pytest.mark.parametrize("shape", ["linear", "cosine"])
def test_profile_phases(shape):
    up, hold, down = 10.0, 20.0, 10.0
    th, w, a = drive_motion(np.array([-1.0, 0.0, 10.0, 20.0, 30.0, 40.0, 45.0]), W, up, hold, down, shape)
    assert w.tolist() == pytest.approx([0, 0, W, W, W, 0, 0], abs=1e-9)
    # each ramp turns the gear through omega*T/2, for either shape
    assert th[2] == pytest.approx(W * up / 2)
    assert th[4] == pytest.approx(W * up / 2 + W * hold)
    assert th[-1] == pytest.approx(W * (up / 2 + hold + down / 2))
    assert a[3] == pytest.approx(0.0, abs=1e-9)
    assert drive_duration(up, hold, down) == 40.0


def test_cosine_acceleration_is_continuous():
    t = np.linspace(0, 40, 400001)
    _, _, a = drive_motion(t, W, 10.0, 20.0, 10.0, "cosine")
    assert np.max(np.abs(np.diff(a))) < 1e-3 * np.max(np.abs(a)) * 10


@pytest.mark.parametrize("shape", ["linear", "cosine"])
def test_scalar_path_equals_array_path(shape):
    t = np.linspace(-1, 42, 977)
    arr = np.array(drive_motion(t, W, 10.0, 20.0, 10.0, shape))
    sc = np.array([drive_motion(float(x), W, 10.0, 20.0, 10.0, shape, SCALAR) for x in t]).T
    assert np.allclose(arr, sc, rtol=1e-14, atol=1e-9)


def test_unknown_shape():
    with pytest.raises(ValueError, match="ramp shape"):
        drive_motion(1.0, W, 1, 1, 1, "square")
