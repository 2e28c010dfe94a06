import warnings

import gsw
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import ctdkit
from ctdkit.binning import bin_average_array, bin_edges, bin_index
from ctdkit.exceptions import ImplausibleValueWarning, MissingLatitudeWarning, ProfileSchemaError
from ctdkit.legs import find_legs


def test_make_profile_attrs_and_cf():
    ds = ctdkit.make_profile(
        depth=[0, 1, 2],
        temperature=[20, 19, 18],
        latitude=41.1,
        longitude=-8.6,
        start_time="2019-07-01T12:00:00",
        instrument="SBE 9",
        source_file="x.cnv",
    )
    assert ds["temperature"].attrs["standard_name"] == "sea_water_temperature"
    assert ds["depth"].attrs["positive"] == "down"
    assert ds.attrs["start_time"] == "2019-07-01T12:00:00Z"
    assert ds.attrs["latitude"] == 41.1 and ds.attrs["instrument"] == "SBE 9"


def test_make_profile_shape_mismatch_names_variable():
    with pytest.raises(ValueError, match=r"depth must have the same shape as temperature \(3,\)"):
        ctdkit.make_profile(depth=[0, 1], temperature=[1, 2, 3])


def test_make_profile_needs_depth_or_pressure():
    with pytest.raises(ValueError, match="needs depth"):
        ctdkit.make_profile(temperature=[1, 2, 3])


def test_non_numeric_temperature():
    with pytest.raises(TypeError, match="temperature must be numeric"):
        ctdkit.make_profile(depth=[0, 1], temperature=["a", "b"])


def test_pressure_to_depth_with_latitude_matches_gsw():
    p = np.array([0.0, 10.0, 100.0, 1000.0, 5000.0])
    for lat in (-60.0, 0.0, 30.0, 71.3):
        np.testing.assert_allclose(
            ctdkit.pressure_to_depth(p, lat), -gsw.z_from_p(p, lat), rtol=0, atol=1e-9
        )
    # TEOS-10 check value (gsw z_from_p at 1000 dbar, 30°N, standard ocean)
    assert ctdkit.pressure_to_depth(1000.0, 30.0) == pytest.approx(990.808, abs=1e-3)
    np.testing.assert_allclose(
        ctdkit.depth_to_pressure(ctdkit.pressure_to_depth(p, 12.0), 12.0), p, atol=1e-8
    )


def test_pressure_to_depth_rejects_bad_latitude():
    with pytest.raises(ValueError, match="latitude must be within"):
        ctdkit.pressure_to_depth([1.0], 95.0)
    with pytest.raises(TypeError, match="latitude must be a number"):
        ctdkit.pressure_to_depth([1.0], None)


def test_missing_latitude_warns_naming_assumption():
    with pytest.warns(MissingLatitudeWarning, match="assuming latitude 45.0"):
        ds = ctdkit.make_profile(pressure=[0, 100.0], temperature=[10, 9])
    assert ds.attrs["depth_latitude_assumed"] == 45.0
    assert "gsw.z_from_p" in ds.attrs["history"]
    np.testing.assert_allclose(ds["depth"], -gsw.z_from_p([0, 100.0], 45.0))


def test_validator_missing_variables():
    with pytest.raises(ProfileSchemaError, match="no 'temperature'"):
        ctdkit.validate_profile(xr.Dataset({"depth": ("sample", [1.0])}))
    with pytest.raises(ProfileSchemaError, match="no 'depth'"):
        ctdkit.validate_profile(xr.Dataset({"temperature": ("sample", [1.0])}))
    with pytest.raises(TypeError, match="must be an xarray.Dataset"):
        ctdkit.validate_profile({"temperature": [1]})


def test_validator_wrong_dims():
    ds = xr.Dataset(
        {"temperature": (("sample", "cast"), np.zeros((2, 2))), "depth": ("sample", [0.0, 1])}
    )
    with pytest.raises(ProfileSchemaError, match="last dimension"):
        ctdkit.validate_profile(ds)


@pytest.mark.parametrize(
    ("temperature", "depth", "match"),
    [
        ([290.0, 289.0, 288.0], [0, 1, 2], "kelvin or °F"),
        ([20.0, 19.0, 18.0], [0, np.nan, 2], "non-finite depth"),
        ([20.0, 19.0, 18.0], [-10, -9, 2], "above the surface"),
    ],
)
def test_validator_implausible_values(temperature, depth, match):
    ds = ctdkit.make_profile(depth=depth, temperature=temperature, validate=False)
    with pytest.warns(ImplausibleValueWarning, match=match):
        ctdkit.validate_profile(ds)
    with pytest.raises(ProfileSchemaError, match=match):
        ctdkit.validate_profile(ds, strict=True)


def test_split_legs_yoyo_and_mask():
    z = np.r_[
        np.zeros(5), np.linspace(0, 20, 41), np.linspace(19.5, 5, 30), np.linspace(5.5, 25, 40)
    ]
    ds = ctdkit.make_profile(depth=z, temperature=20 - 0.2 * z)
    out = ctdkit.split_legs(ds)
    assert out["leg_direction"].values.tolist() == ["down", "up", "down"]
    assert out.sizes["sample"] == ds.sizes["sample"]  # nothing removed
    leg = out["leg"].values
    assert (leg[:4] == -1).all()  # surface soak is in no leg
    for k in range(3):
        zz = z[leg == k]
        assert zz.max() - zz.min() >= 14
    up = ctdkit.select_leg(ds, "up")
    assert up["depth"].values[0] == pytest.approx(19.5)
    assert up["depth"].values[-1] == pytest.approx(5.0)
    down = ctdkit.select_leg(ds, "down")
    assert down["depth"].values[-1] == pytest.approx(20.0)  # the deepest sample ends the down leg
    with pytest.raises(ValueError, match="leg must be in 0…2"):
        ctdkit.select_leg(ds, 5)


def test_select_leg_on_a_subset_of_labelled_samples():
    # the leg labels of split_legs survive a subset of the samples: "down" is the first
    # down leg that has samples there, and a leg number without samples is an error
    z = np.r_[np.linspace(0, 20, 41), np.linspace(19.5, 0, 40), np.linspace(0.5, 20, 40)]
    legs = ctdkit.split_legs(ctdkit.make_profile(depth=z, temperature=20 - 0.2 * z))
    part = legs.isel(sample=np.flatnonzero(legs["leg"].values >= 1))
    down = ctdkit.select_leg(part, "down")
    assert down.attrs["leg"] == 2 and down.sizes["sample"] == 40
    with pytest.raises(ValueError, match="leg 0 has no samples here; found legs \\[1, 2\\]"):
        ctdkit.select_leg(part, 0)
    with pytest.raises(ValueError, match="no down leg"):
        ctdkit.select_leg(legs.isel(sample=np.flatnonzero(legs["leg"].values == 1)), "down")


def test_split_legs_ignores_single_garbage_scan():
    # BED0302-like: first scan reads 163.9 dbar, then a normal down/up cast
    z = np.r_[163.9, np.linspace(0.5, 50, 100), np.linspace(49.5, 0.5, 99)]
    legs = find_legs(z)
    assert legs.direction.tolist() == [1, -1]
    assert legs.leg[0] == -1 or z[legs.leg == 0].max() < 60


def test_find_legs_nan_and_flat():
    assert find_legs([np.nan, np.nan, 1.0]).n_legs == 0
    assert find_legs(np.ones(50)).n_legs == 0
    r = find_legs(np.r_[np.nan, np.linspace(0, 10, 20)])
    assert r.leg[0] == -1 and r.direction.tolist() == [1]


def test_bin_average_last_bin_and_nan():
    z = np.array([0.0, 0.5, 0.99, 1.0, 2.5, 3.0])
    t = np.array([1.0, 3.0, np.nan, 5.0, 7.0, 9.0])
    r = bin_average_array(z, t, 1.0)
    np.testing.assert_array_equal(r.edges, [0, 1, 2, 3, 4])
    np.testing.assert_array_equal(r.centers, [0.5, 1.5, 2.5, 3.5])
    np.testing.assert_array_equal(r.mean, [2.0, 5.0, 7.0, 9.0])  # 3.0 (deepest) kept in its own bin
    np.testing.assert_array_equal(r.count, [2, 1, 1, 1])
    # user stop at the deepest sample: last bin closed on the right
    r2 = bin_average_array(z, t, 1.0, start=0.0, stop=3.0)
    np.testing.assert_array_equal(r2.mean, [2.0, 5.0, 8.0])


def test_bin_average_empty_bin_is_nan():
    r = bin_average_array([0.1, 2.2], [1.0, 2.0], 1.0)
    assert np.isnan(r.mean[1]) and r.count[1] == 0


def test_bin_average_many_casts():
    z = np.tile(np.linspace(0, 9.99, 100), (3, 1))
    t = np.arange(3)[:, None] + z
    r = bin_average_array(z, t, 2.0)
    assert r.mean.shape == (3, 5)
    np.testing.assert_allclose(r.mean[2] - r.mean[0], 2.0)


def test_bin_index_nan_and_outside():
    np.testing.assert_array_equal(
        bin_index([np.nan, -1.0, 0.0, 2.0], [0.0, 1.0, 2.0]), [-1, -1, 0, 1]
    )
    with pytest.raises(ValueError, match="spacing must be finite and > 0"):
        bin_edges([0, 1], 0.0)
    with pytest.raises(ValueError, match="no finite value"):
        bin_edges([np.nan], 1.0)


def test_bin_average_dataset():
    z = np.linspace(0, 10, 1001)
    ds = ctdkit.make_profile(depth=z, temperature=20 - z, salinity=35 + 0 * z, latitude=10.0)
    b = ctdkit.bin_average(ds, 0.5)
    assert b["depth"].attrs["units"] == "m"
    assert set(b.data_vars) == {"temperature", "salinity", "count"}
    assert int(b["count"].sum()) == 1001
    assert b.attrs["bin_spacing_m"] == 0.5 and "bin_average" in b.attrs["history"]
    # each bin holds 50 samples 0.01 m apart starting at its top edge: mean depth = centre - 0.005
    np.testing.assert_allclose(b["temperature"].values[:-1], 20 - (b["depth"].values[:-1] - 0.005))
    assert b["temperature"].values[-1] == 10.0  # the deepest sample has its own (last) bin


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0, 100, allow_nan=False), min_size=1, max_size=200),
    st.sampled_from([0.1, 0.5, 1.0, 1.6, 5.0]),
)
def test_binning_conserves_each_bin_mean(zs, spacing):
    z = np.asarray(zs)
    rng = np.random.default_rng(len(zs))
    t = rng.normal(10, 2, z.size)
    r = bin_average_array(z, t, spacing)
    idx = bin_index(z, r.edges)
    assert (idx >= 0).all()  # no sample dropped
    for k in np.unique(idx):
        assert r.mean[k] == pytest.approx(t[idx == k].mean(), rel=1e-12, abs=1e-12)
    assert r.count.sum() == z.size


def test_stack_casts_pads_and_keeps_metadata():
    a = ctdkit.make_profile(depth=[0, 1, 2], temperature=[3, 2, 1], latitude=10.0, source_file="a")
    b = ctdkit.make_profile(depth=[0, 1], temperature=[4, 3], latitude=11.0, source_file="b")
    s = ctdkit.stack_casts([a, b])
    assert s["temperature"].dims == ("cast", "sample")
    assert np.isnan(s["temperature"].values[1, 2])
    assert s["source_file"].values.tolist() == ["a", "b"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctdkit.validate_profile(s)


def test_a_reversal_inside_the_median_window_leaves_no_empty_leg():
    # found by hypothesis (test_invariants): a 2 m dip shorter than the median window moved
    # the up-leg's two turns onto each other, leaving leg 1 without samples and select_leg(1)
    # raising; the empty leg is dropped and its two down-neighbours join
    from ctdkit.legs import find_legs

    z = np.abs(np.cumsum(np.r_[np.full(170, 0.5), -2.0, 0.5, 2.0, 0.5, -2.0]))
    r = find_legs(z, min_span=1.0)
    counts = np.bincount(r.leg[r.used], minlength=r.n_legs)
    assert r.direction.tolist() == [1] and counts.tolist() == [174]
    ds = ctdkit.split_legs(ctdkit.make_profile(depth=z, temperature=20.0 - 0.01 * z))
    assert ctdkit.select_leg(ds, 0).sizes["sample"] == 174


@settings(max_examples=80, deadline=None)
@given(
    x=arrays(np.float64, st.integers(1, 200), elements=st.floats(-50, 50, width=32)),
    window=st.sampled_from([1, 3, 4, 5, 7, 9]),
)
def test_running_median_is_scipy_median_filter(x, window):
    # the compiled odd-window loop gives scipy's numbers exactly (a median is one of the values)
    from scipy import ndimage

    from ctdkit.legs import running_median

    expected = ndimage.median_filter(x, size=window, mode="mirror")
    np.testing.assert_array_equal(running_median(x, window), expected)


@settings(max_examples=150, deadline=None)
@given(
    t=arrays(
        np.float64,
        st.integers(1, 12),
        elements=st.sampled_from([-5.0, -3.0, 0.0, 20.0, 40.0, 41.0, 300.0, np.nan, np.inf]),
    )
)
def test_temperature_median_warning_exactly_when_the_median_is_out_of_range(t):
    # validate_profile counts instead of taking the median when it can: same verdict
    finite = t[np.isfinite(t)]
    expected = finite.size > 0 and not -3.0 <= np.median(finite) <= 40.0
    ds = ctdkit.make_profile(depth=np.arange(t.size, dtype=float), temperature=t, validate=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ctdkit.validate_profile(ds)
    assert any("temperature median" in str(w.message) for w in caught) == expected
