import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from vibroopt.physics.drag import (DragCurve, DragTableError, bluff_body_drag, correct_backward,
                                   mix, resample, scale_backward, scale_backward_by)

V = np.linspace(-8, 8, 17)


def quad_curve(cf=300.0, cb=1200.0, source="test"):
    return DragCurve(V, np.where(V < 0, cb * V * np.abs(V), cf * V * V + 50 * V), source=source)


def test_interpolant_is_scipy_pchip():
    c = quad_curve()
    x = np.linspace(-7.99, 7.99, 2001)
    ref = PchipInterpolator(V, c.force[0])
    assert np.allclose(c(x), ref(x), rtol=1e-12, atol=1e-8)
    assert np.allclose(c.slope(x), ref.derivative()(x), rtol=1e-10, atol=1e-6)
    assert c(0.0) == 0.0


def test_table_points_reproduced_and_monotone():
    c = quad_curve()
    assert np.allclose(c(V), c.force[0])
    x = np.linspace(-20, 20, 20001)
    assert np.all(np.diff(c(x)) > 0)


def test_quadratic_extension_matched_at_ends():
    c = quad_curve()
    f8, fm8 = c(8.0), c(-8.0)
    assert c(16.0) == pytest.approx(4 * f8)
    assert c(-12.0) == pytest.approx(fm8 * (12 / 8) ** 2)
    assert c.outside(np.array([-8.5, 0.0, 8.0, 9.0])).tolist() == [True, False, False, True]


def test_scalar_function_matches_array():
    c = quad_curve()
    g = c.scalar_function()
    x = np.linspace(-12, 12, 3001)
    assert np.array_equal(np.array([g(v) for v in x]), c(x))


def test_batch_rows_are_independent():
    a, b = quad_curve(), scale_backward(quad_curve(), 2.0)
    batch = DragCurve.stack([a, b])
    v = np.array([[-3.0, 2.0], [-3.0, 2.0]])
    out = batch(v)
    assert out[0, 0] == pytest.approx(a(-3.0)) and out[1, 0] == pytest.approx(2 * a(-3.0))
    assert out[0, 1] == out[1, 1] == pytest.approx(a(2.0))
    with pytest.raises(ValueError, match="batch size"):
        batch(np.zeros(3))


def test_scale_backward_constant():
    c = quad_curve()
    s = scale_backward(c, 1.2)
    assert s(-4.0) == pytest.approx(1.2 * c(-4.0))
    assert s(3.5) == pytest.approx(c(3.5))


def test_scale_backward_by_function_of_speed():
    c = quad_curve()
    s = scale_backward_by(c, lambda u: 1 + 2 * np.exp(-u / 2))
    for v in (-1.0, -2.0, -6.0):
        assert s(v) == pytest.approx(c(v) * (1 + 2 * np.exp(v / 2)))
    assert s(2.0) == pytest.approx(c(2.0))


def test_mix_takes_each_branch():
    fwd = quad_curve(cf=100.0, cb=100.0)
    bwd = DragCurve(np.linspace(-8, 8, 9), np.linspace(-8, 8, 9) * 1000.0)
    m = mix(fwd, bwd)
    assert m(-3.0) == pytest.approx(-3000.0)
    assert m(5.0) == pytest.approx(fwd(5.0))
    assert np.array_equal(m.velocity, np.concatenate([np.linspace(-8, -2, 4), V[V >= 0]]))


def test_correct_backward_by_forward_ratio():
    c = quad_curve()
    num = quad_curve(cf=150.0)
    out = correct_backward(c, num, c)
    for v in (-2.0, -5.0):
        assert out(v) == pytest.approx(c(v) * num(-v) / c(-v))
    assert out(4.0) == pytest.approx(c(4.0))


def test_resample_keeps_values():
    c = quad_curve()
    r = resample(c, np.linspace(-8, 8, 33))
    assert np.allclose(r(V), c(V))


def test_bluff_body():
    assert bluff_body_drag(-2.0, 3.0, 1.0, density=1000.0) == pytest.approx(-6000.0)


@pytest.mark.parametrize("velocity,force,match", [
    ([-1, 1, 2], [-1, 1, 2], "velocity_m_s = 0"),
    ([-1, 0, 1], [-1, 0.5, 1], "row 2: force_N at velocity 0 must be 0"),
    ([-1, 0, 0, 1], [-1, 0, 0, 1], "row 3: velocity_m_s 0 does not increase"),
    ([-2, -1, 0, 1], [-3, 1, 0, 1], "row 2: force_N 1 at velocity -1 must have the sign"),
    ([-2, -1, 0, 1, 2], [-3, -1, 0, 2, 1.5], "row 5: force_N 1.5 does not increase"),
    ([0, 1, 2], [0, 1, 2], "both a backward"),
    ([-1, 0, np.nan], [-1, 0, 1], "row 3: velocity_m_s is not a finite number"),
    ([-1, 0], [-1, 0], "at least 3 rows"),
])
def test_bad_tables(velocity, force, match):
    with pytest.raises(DragTableError, match=match):
        DragCurve.from_points(velocity, force)


def test_csv_round_trip_and_errors(tmp_path):
    c = quad_curve()
    p = tmp_path / "c.csv"
    c.to_csv(p, header="made for a test\nsecond line")
    text = p.read_text()
    assert text.startswith("# made for a test\n# second line\nvelocity_m_s,force_N\n")
    back = DragCurve.from_csv(p)
    assert np.allclose(back.force, c.force) and back.source == str(p)

    bad = tmp_path / "bad.csv"
    bad.write_text("# comment\nvelocity_m_s,force_N\n-1,-5\n0,0\n1,abc\n")
    with pytest.raises(DragTableError, match=r"bad.csv: line 5: not a number"):
        DragCurve.from_csv(bad)
    bad.write_text("velocity,force\n-1,-5\n0,0\n1,5\n")
    with pytest.raises(DragTableError, match="line 1: header must have columns velocity_m_s,force_N"):
        DragCurve.from_csv(bad)
    bad.write_text("velocity_m_s,force_N\n# note\n-1,-5\n0,0\n1,-5\n")
    with pytest.raises(DragTableError, match=r"line 5: force_N -5 at velocity 1 must have the sign"):
        DragCurve.from_csv(bad)
    with pytest.raises(DragTableError, match="cannot be read"):
        DragCurve.from_csv(tmp_path / "missing.csv")
    bad.write_text("velocity_m_s,force_N\n-1,-5,3\n")
    with pytest.raises(DragTableError, match="line 2: expected 2 fields"):
        DragCurve.from_csv(bad)


def test_scale_branches_batched():
    from vibroopt.physics.drag import scale_branches

    c = quad_curve()
    s = scale_branches(c, forward=[1.0, 2.0], backward=[3.0, 0.5])
    out = s(np.array([[-2.0, 3.0], [-2.0, 3.0]]))
    assert out[0].tolist() == pytest.approx([3 * c(-2.0), c(3.0)])
    assert out[1].tolist() == pytest.approx([0.5 * c(-2.0), 2 * c(3.0)])
    assert scale_branches(c).source == c.source


def test_value_and_slope_is_the_call_and_the_derivative():
    # a batch of two curves, evaluated inside the table and on both extensions
    v = np.array([-4.0, -2.0, -0.5, 0.0, 0.5, 2.0, 4.0])
    batch = DragCurve(v, np.vstack([v * np.abs(v), 3.0 * v + v * np.abs(v)]))
    x = np.array([[-6.0, -1.3, 0.2, 1.7, 5.0], [-5.0, -0.7, 0.4, 3.1, 8.0]])
    value, slope = batch.value_and_slope(x)
    np.testing.assert_array_equal(value, batch(x))
    np.testing.assert_array_equal(slope, batch.slope(x))
    step = 1e-6
    np.testing.assert_allclose(slope, (batch(x + step) - batch(x - step)) / (2 * step), rtol=1e-6)


def test_a_batch_s_rows_keep_their_slopes():
    """``take`` and ``row`` slice the node slopes: the same as a curve built from those rows."""
    rng = np.random.default_rng(3)
    v = np.linspace(-8.0, 8.0, 33)
    forces = np.sign(v) * v ** 2 * rng.uniform(100.0, 400.0, (20, 1)) + rng.normal(0.0, 5.0, (20, 33))
    batch = DragCurve(v, forces, validate=False)
    index = np.array([3, 7, 7, 1, 19])
    part, alone = batch.take(index), DragCurve(v, forces[index], validate=False)
    np.testing.assert_array_equal(part._slope, alone._slope)
    np.testing.assert_array_equal(part(np.full(5, 2.3)), alone(np.full(5, 2.3)))
    one = batch.row(4)
    np.testing.assert_array_equal(one._slope, DragCurve(v, forces[4], validate=False)._slope)
    assert one.n_curves == 1
