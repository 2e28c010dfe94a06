import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctdkit import datasets
from ctdkit.analytic import ParabolaProfile, SigmoidProfile
from ctdkit.sensors.slopes import (
    TABLE_5_1,
    array_slopes,
    fit_sensor_slopes,
    lsq_slope,
    profile_function,
    sensor_offsets,
    simulate_vehicle,
    vehicle_track,
)

finite = st.floats(-50, 50, allow_nan=False, allow_infinity=False)


def test_table_5_1_spacings():
    # thesis table 5.1: 6 -> 0.2, 5 -> 0.25, 4 -> 0.33, 3 -> 0.5, 2 -> 1 m over a 1 m body
    for n, spacing in TABLE_5_1.items():
        off = sensor_offsets(n)
        assert off[0] == 0.0 and off[-1] == 1.0
        np.testing.assert_allclose(np.diff(off), spacing, atol=0.0034)


def test_pseudo_inverse_eq_5_7():
    # eq. 5.7: X = (A'A)^-1 A' B with A = [1, z]
    rng = np.random.default_rng(1)
    z = np.sort(rng.uniform(0, 1, 6))
    t = rng.normal(20, 1, 6)
    a = np.column_stack([np.ones_like(z), z])
    x = np.linalg.pinv(a) @ t
    r = fit_sensor_slopes(t, z)
    assert float(r.dtdz) == pytest.approx(x[1], rel=1e-12)
    assert float(r.gradient) == pytest.approx(-x[1], rel=1e-12)
    zmid = 0.5 * (z.min() + z.max())
    assert float(r.depth) == pytest.approx(zmid)
    assert float(r.temperature) == pytest.approx(x[0] + x[1] * zmid, rel=1e-12)


def test_three_even_sensors_equal_two_end_sensors_fig_5_5():
    # fig. 5.5: a1 of three evenly spaced sensors == a1 of the two end sensors, only a0 changes
    p = SigmoidProfile.from_span("tanh", 3.5)
    pos = np.linspace(12.0, 18.0, 41)
    three = array_slopes(p, pos, sensor_offsets(3))
    two = array_slopes(p, pos, sensor_offsets(2))
    np.testing.assert_allclose(three.dtdz, two.dtdz, rtol=1e-12, atol=1e-15)
    assert not np.allclose(three.temperature, two.temperature)  # a0 differs on a curved profile
    # moving the middle sensor changes the slope
    moved = array_slopes(p, pos, [0.0, 0.3, 1.0])
    assert np.max(np.abs(moved.dtdz - two.dtdz)) > 1e-3


def test_linear_profile_gives_exact_slope():
    z = np.linspace(5, 25, 11)
    for n in (2, 3, 4, 5, 6):
        r = array_slopes(lambda x: 12.0 - 0.3 * x, z, sensor_offsets(n))
        np.testing.assert_allclose(r.gradient, 0.3, rtol=1e-10)
        np.testing.assert_allclose(r.dtdz, -0.3, rtol=1e-10)
        np.testing.assert_allclose(r.depth, z - 0.5)


@settings(max_examples=60, deadline=None)
@given(
    a=finite,
    b=st.floats(-5, 5, allow_nan=False),
    base=st.floats(1, 100),
    offsets=st.lists(st.floats(0, 5), min_size=2, max_size=8, unique=True).filter(
        lambda o: max(o) - min(o) > 0.05
    ),
)
def test_slope_of_linear_is_b_for_any_offsets(a, b, base, offsets):
    z = base - np.asarray(offsets)
    assert float(lsq_slope(z, a + b * z)) == pytest.approx(b, abs=1e-8 * (1 + abs(a)))


@settings(max_examples=60, deadline=None)
@given(t=st.lists(finite, min_size=3, max_size=3), z0=st.floats(0, 100), h=st.floats(0.1, 5))
def test_middle_sensor_never_matters(t, z0, h):
    z = np.array([z0, z0 + h / 2, z0 + h])
    np.testing.assert_allclose(lsq_slope(z, t), (t[2] - t[0]) / (z[2] - z[0]), rtol=1e-9, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(t=st.lists(finite, min_size=4, max_size=4), shift=finite)
def test_slope_invariant_to_order_and_offset(t, shift):
    z = np.array([3.0, 3.4, 3.7, 4.0])
    order = np.array([2, 0, 3, 1])
    s = lsq_slope(z, t)
    np.testing.assert_allclose(lsq_slope(z[order], np.asarray(t)[order]), s, atol=1e-9)
    np.testing.assert_allclose(lsq_slope(z, np.asarray(t) + shift), s, atol=1e-8)


def test_vectorised_over_leading_dims_and_nan():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(3, 4, 5))
    z = np.linspace(0, 1, 5)
    r = fit_sensor_slopes(v, z)
    assert r.dtdz.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            assert r.dtdz[i, j] == pytest.approx(np.polyfit(z, v[i, j], 1)[0], rel=1e-10)
    v[0, 0, 2] = np.nan
    r2 = fit_sensor_slopes(v, z)
    keep = [0, 1, 3, 4]
    assert r2.dtdz[0, 0] == pytest.approx(np.polyfit(z[keep], v[0, 0, keep], 1)[0])
    assert r2.n_sensors[0, 0] == 4
    v[1, 1, 1:] = np.nan
    r3 = fit_sensor_slopes(v, z)
    assert np.isnan(r3.dtdz[1, 1]) and np.isnan(r3.depth[1, 1]) and r3.n_sensors[1, 1] == 1


def test_profile_forms_agree():
    p = ParabolaProfile()
    ds = datasets.load("thesis-parabola")
    z = np.array([5.0, 14.3, 29.0])
    off = sensor_offsets(2)
    exact = array_slopes(p, z, off).gradient
    for form in (ds, p.temperature, (ds["depth"].values, ds["temperature"].values)):
        # the sampled forms hit the analytic values: the sensors sit on sample depths
        np.testing.assert_allclose(array_slopes(form, z, off).gradient, exact, atol=1e-12)
    f = profile_function(ds)
    assert f.depth_range == (0.0, 30.0)
    assert np.isnan(f(np.array([31.0]))[0])


def test_vehicle_record_thesis_sampling():
    # thesis §5.1.1: upward from 30 m at 1 m/s, logging every 15 ms, sensors over 1 m
    rec = simulate_vehicle(datasets.analytic("tanh"), 6)
    assert rec.depth.shape == rec.temperature.shape == (rec.time.size, 6)
    np.testing.assert_allclose(np.diff(rec.depth[:, 0]), -0.015, atol=1e-12)
    np.testing.assert_allclose(np.diff(rec.time), 0.015, atol=1e-12)
    assert rec.depth[0, 0] == 30.0 and rec.depth[-1, -1] >= 0.0 and rec.depth[-1, -1] < 0.015
    np.testing.assert_allclose(rec.depth[0], 30.0 - np.linspace(0, 1, 6))
    s = rec.slopes()
    assert s.gradient.shape == rec.time.shape
    # the array resolves the tanh peak (2.10 °C/m) to within its 1 m smoothing
    assert np.max(s.gradient) == pytest.approx(
        float(datasets.analytic("tanh").max_gradient()), rel=0.1
    )


def test_vehicle_downward():
    t, z = vehicle_track([0.0, 0.5], log_period=1.0, start_depth=0.0, end_depth=3.0)
    assert z[0].tolist() == [0.5, 0.0] and z[-1].tolist() == [2.5, 2.0]
    assert t.tolist() == [0.0, 1.0, 2.0]


def test_errors():
    with pytest.raises(ValueError, match="n_sensors must be >= 2; found 1"):
        sensor_offsets(1)
    with pytest.raises(TypeError, match="n_sensors must be an integer; found 2.5"):
        sensor_offsets(2.5)
    with pytest.raises(ValueError, match="body_length must be finite and > 0; found 0"):
        sensor_offsets(3, 0)
    with pytest.raises(
        ValueError, match=r"Shapes of values and depth must broadcast; found \(3,\)"
    ):
        fit_sensor_slopes([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="need at least 2 sensors along the last axis"):
        fit_sensor_slopes([[1.0]], [[2.0]])
    with pytest.raises(ValueError, match="Shapes of depth and values must broadcast"):
        lsq_slope([1, 2], [1, 2, 3])
    with pytest.raises(TypeError, match="profile must be an analytic profile.*found int"):
        profile_function(3)
    with pytest.raises(ValueError, match="has a 'cast' dimension"):
        profile_function(datasets.load("time-varying"))
    with pytest.raises(ValueError, match="at least 2 finite"):
        profile_function(([1.0, np.nan], [1.0, 2.0]))
    with pytest.raises(ValueError, match="Shapes of depth and temperature must match"):
        profile_function(([1.0, 2.0], [1.0, 2.0, 3.0]))
    with pytest.raises(ValueError, match=r"offsets must be finite and >= 0 \[m\]; found \[-1.0"):
        vehicle_track([-1.0, 0.0])
    with pytest.raises(ValueError, match="does not fit between start_depth 1 m"):
        vehicle_track([0.0, 2.0], start_depth=1, end_depth=0)
    with pytest.raises(ValueError, match="log_period must be finite and > 0"):
        vehicle_track([0.0, 1.0], log_period=0)
