"""Argo, glider trajectories and the ctdkit CF round trip."""

import warnings

import numpy as np
import pytest
import xarray as xr

import ctdkit
from ctdkit.exceptions import InsufficientDataWarning

ARGO = {  # file -> (N_PROF, N_LEVELS, latitude of profile 0) from MANIFEST.md
    "D4901079_007.nc": (1, 72, 41.02),
    "D2902269_009.nc": (1, 336, 15.89),
    "D4902337_219.nc": (2, 501, 44.26),
    "D4903224_012.nc": (2, 1011, 14.81),
}


@pytest.mark.parametrize("name", sorted(ARGO))
def test_argo_profiles(shared_data, name):
    nprof, nlev, lat = ARGO[name]
    path = shared_data / "argo" / name
    ds = ctdkit.read(path)
    assert ds["temperature"].dims == ("cast", "sample")
    assert dict(ds.sizes) == {"cast": nprof, "sample": nlev}
    assert float(ds["latitude"][0]) == pytest.approx(lat, abs=0.01)
    raw = xr.open_dataset(path)
    for i in range(nprof):
        p = ds["pressure"].values[i]
        ok = np.isfinite(p)
        expected = ctdkit.pressure_to_depth(p[ok], float(raw["LATITUDE"][i]))
        np.testing.assert_allclose(ds["depth"].values[i][ok], expected)
        # 'prefer': TEMP_ADJUSTED where filled (these are delayed-mode files)
        adj = raw["TEMP_ADJUSTED"].values[i]
        if np.isfinite(adj).any():
            np.testing.assert_allclose(ds["temperature"].values[i], adj, equal_nan=True)
            assert ds["temperature_source"].values[i] == "adjusted"
    assert ds["temperature_qc"].attrs["flag_meanings"].startswith("no_qc good")
    assert np.issubdtype(ds["time"].dtype, np.datetime64)


def test_argo_qc_flags_and_mask(shared_data):
    path = shared_data / "argo" / "D2902269_009.nc"
    ds = ctdkit.read(path)
    # MANIFEST: 336 levels, only 98 have TEMP QC = 1; 235 raw TEMP = 0.0 at PRES = 0 (flag 4)
    assert int((ds["temperature_qc"] == 1).sum()) == 98
    masked = ctdkit.read_netcdf(path, qc="mask")
    assert int(np.isfinite(masked["temperature"]).sum()) == 98
    raw = ctdkit.read_netcdf(path, adjusted="raw")
    assert raw["temperature_source"].values.tolist() == ["raw"]
    assert int((raw["temperature"].values == 0.0).sum()) >= 235


def test_argo_all_bad_profile_is_flagged(shared_data):
    path = shared_data / "argo" / "D1901584_124.nc"
    with pytest.warns(InsufficientDataWarning, match=r"profile 0: no temperature passes Argo QC"):
        ds = ctdkit.read(path)
    assert (ds["temperature_qc"].values == 4).all()
    assert ds["profile_temperature_qc"].values.tolist() == ["F"]
    assert "no temperature passes QC" in ds.attrs["history"]
    # raw values are kept (the 26.7 -> 22.9 -> 25.6 °C spike at 65-75 dbar) but flagged
    assert np.nanmax(ds["temperature"].values) == pytest.approx(28.9, abs=0.1)
    with pytest.warns(InsufficientDataWarning):
        masked = ctdkit.read_netcdf(path, qc="mask")
    assert not np.isfinite(masked["temperature"]).any()


def test_argo_options_are_checked(shared_data):
    with pytest.raises(ValueError, match="adjusted must be one of"):
        ctdkit.read_netcdf(shared_data / "argo" / "D4901079_007.nc", adjusted="best")


GLIDER = {  # file -> samples (MANIFEST.md)
    "dfo-eva035-20190718.nc": 5521,
    "voto_nrt.nc": 2868,
    "p5420304.nc": 1098,
}


@pytest.mark.parametrize("name", sorted(GLIDER))
def test_glider_trajectories(shared_data, name):
    path = shared_data / "glider" / name
    ds = ctdkit.read(path)
    assert ds.sizes["sample"] == GLIDER[name]
    t = ds["time"].values
    assert (np.diff(t[~np.isnat(t)]).astype(np.int64) >= 0).all()
    raw = xr.open_dataset(path)
    src = ds["depth"].attrs["source_name"]
    assert src == ("ctd_depth" if name.startswith("p54") else "depth")
    order = np.argsort(raw["ctd_time" if name.startswith("p54") else "time"].values, kind="stable")
    np.testing.assert_allclose(ds["temperature"].values, raw["temperature"].values[order])
    legs = ctdkit.split_legs(ds)
    assert legs.sizes["legs"] >= 2


def test_glider_max_depth(shared_data):
    ds = ctdkit.read(shared_data / "glider" / "dfo-eva035-20190718.nc")
    assert float(ds["depth"].max()) == pytest.approx(705, abs=1)  # MANIFEST: to 705 m
    ds = ctdkit.read(shared_data / "glider" / "p5420304.nc")
    assert float(ds["depth"].max()) == pytest.approx(1011, abs=2)  # MANIFEST: to 1011 m


def _trajectory(tmp_path, **names):
    n = 6
    t = np.datetime64("2020-01-01T00:00") + np.arange(n)[::-1].astype("timedelta64[m]")
    d = np.array([np.nan, np.nan, 1.0, 5.0, 10.0, 20.0])[::-1]
    temp = np.array([30.0, 31.0, 15.0, 14.0, 12.0, 10.0])[::-1]
    ds = xr.Dataset(
        {
            names.get("t", "TEMP"): (("obs",), temp, {"units": "Celsius"}),
            names.get("z", "depth"): (("obs",), d),
            "time": (("obs",), t),
            "lat": (("obs",), np.full(n, 40.0)),
        }
    )
    p = tmp_path / "traj.nc"
    ds.to_netcdf(p)
    return p


def test_trajectory_nan_depth_kept_not_valid(tmp_path):
    ds = ctdkit.read(_trajectory(tmp_path))
    # the file is in reverse time order: sorted, on-deck NaN-depth samples (T 30-31 °C)
    # kept first with depth_qc = 9, and left out of validation (no ImplausibleValueWarning)
    assert ds["depth"].values[2:].tolist() == [1.0, 5.0, 10.0, 20.0]
    assert np.isnan(ds["depth"].values[:2]).all()
    assert ds["temperature"].values[:2].tolist() == [30.0, 31.0]
    assert ds["depth_qc"].values.tolist() == [9, 9, 1, 1, 1, 1]
    assert ds.attrs["latitude"] == 40.0
    assert "sorted into time order" in ds.attrs["history"]


def test_trajectory_caller_mapping(tmp_path):
    p = _trajectory(tmp_path, t="sci_water_temp", z="m_depth")
    with pytest.raises(ctdkit.FileFormatError, match=r"no temperature variable.*sci_water_temp"):
        ctdkit.read(p)
    ds = ctdkit.read(p, variables={"temperature": "sci_water_temp", "depth": "m_depth"})
    assert ds["temperature"].values[-1] == 10.0 and ds["depth"].values[-1] == 20.0


def test_round_trip_every_real_format(shared_data, tmp_path):
    files = [
        "ctd/CTD_with_sigma_e00.cnv",
        "ctd/d200321-001.ctd.gz",
        "argo/D4902337_219.nc",
        "glider/voto_nrt.nc",
        "lake/Sparkling.daily.wtr",
        "xbt/XBT.EDF",
    ]
    for k, f in enumerate(files):
        ds = ctdkit.read(shared_data / f)
        out = tmp_path / f"rt{k}.nc"
        ctdkit.write_netcdf(ds, out)
        back = ctdkit.read(out)
        xr.testing.assert_identical(back, ds)


def test_round_trip_flags_history_and_awkward_attrs(tmp_path):
    ds = ctdkit.make_profile(depth=[0.0, 1.0, 2.0], temperature=[10.0, 9.0, 8.0], latitude=1.0)
    ds["temperature_qc"] = (
        ("sample",),
        np.array([1, 4, 1], dtype=np.int8),
        {
            "flag_values": np.array([1, 4], np.int8),
            "flag_meanings": "good bad",
            "flag_masks": np.array([1, 4], np.int8),
        },
    )
    ds = ctdkit.split_legs(ds)
    ds.attrs.update(done=True, nothing=None, params={"a": 1.5, "b": [1, 2]}, seq=[1, "x"])
    ds["temperature"].attrs["checked"] = False
    out = tmp_path / "rt.nc"
    ctdkit.write_netcdf(ds, out)
    back = ctdkit.read(out)
    xr.testing.assert_identical(back, ds)
    assert back.attrs["done"] is True and back.attrs["nothing"] is None
    assert back.attrs["params"] == {"a": 1.5, "b": [1, 2]}
    assert back["temperature"].attrs["checked"] is False
    assert back.attrs["history"] == ds.attrs["history"]
    ds.attrs["bad"] = object()
    with pytest.raises(TypeError, match="global attribute 'bad'"):
        ctdkit.write_netcdf(ds, tmp_path / "bad.nc")


def test_glider_on_deck_samples_kept_but_not_valid(shared_data):
    ds = ctdkit.read(shared_data / "glider" / "dfo-eva035-20190718.nc")
    # depth below valid_min = 0 is missing under CF (xarray alone does not mask it):
    # the on-deck samples have T up to 33 °C (MANIFEST: "mask by depth")
    on_deck = ds["depth_qc"].values == 9
    assert on_deck.sum() == 477 and np.isnan(ds["depth"].values[on_deck]).all()
    assert np.nanmax(ds["temperature"].values[on_deck]) == pytest.approx(33.0844)
    in_water = ds["temperature"].values[~on_deck]
    assert 4.0 < in_water.min() and in_water.max() < 16.0  # MANIFEST: 4.2-15.8 °C in water
    assert (
        "valid_min/valid_max set to NaN (CF): conductivity: 2, pressure: 477, depth: 477"
        in (ds.attrs["history"])
    )
    # the on-deck samples are excluded from binning because their depth is NaN
    b = ctdkit.bin_average(ds, 10.0)
    assert int(b["count"].sum()) == ds.sizes["sample"] - 477


def test_validate_honours_depth_qc():
    ds = ctdkit.make_profile(depth=[np.nan, 1.0], temperature=[30.0, 10.0], validate=False)
    with pytest.warns(ctdkit.exceptions.ImplausibleValueWarning, match="non-finite depth"):
        ctdkit.validate_profile(ds)
    ds["depth_qc"] = (("sample",), np.array([9, 1], np.int8))
    assert ctdkit.validate_profile(ds) is ds


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_attr = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**31), 2**31 - 1),
    st.floats(allow_nan=False, allow_infinity=False),
    st.text(st.characters(codec="ascii", exclude_categories=["Cc"]), min_size=1, max_size=8),
    st.dictionaries(st.text("abc", min_size=1, max_size=3), st.integers(0, 9), max_size=3),
    st.lists(st.integers(0, 9), max_size=3),
)


@settings(max_examples=20, deadline=None)
@given(st.dictionaries(st.text("xyz", min_size=1, max_size=4), _attr, max_size=5))
def test_write_read_round_trip_any_attrs(tmp_path_factory, attrs):
    ds = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[10.0, 9.5], attrs=attrs)
    out = tmp_path_factory.mktemp("rt") / "a.nc"
    ctdkit.write_netcdf(ds, out)
    back = ctdkit.read(out)
    assert back.attrs == ds.attrs
    assert {k: type(v) for k, v in back.attrs.items()} == {k: type(v) for k, v in ds.attrs.items()}


# ---------------------------------------------------------------- fill attributes, position


@pytest.mark.parametrize(
    "attrs", [{"missing_value": "-999"}, {"_FillValue": "-999"}, {"missing_value": -999.0}]
)
def test_fill_attributes_round_trip_as_metadata_without_warning(tmp_path, attrs):
    ds = ctdkit.make_profile(depth=[0.0, 1.0, 2.0], temperature=[10.0, 9.0, 8.0])
    ds["temperature"].attrs.update(attrs)
    out = tmp_path / "fill.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no SerializationWarning, no unnamed error
        ctdkit.write_netcdf(ds, out)
        back = ctdkit.read(out)
    assert back.identical(ds)


@pytest.mark.parametrize(
    ("value", "expected"),
    [(np.float32(45.5), 45.5), (np.int16(45), 45.0), ("45.5", 45.5), ("N45", None)],
)
def test_global_latitude_of_a_trajectory_is_kept_and_used(tmp_path, value, expected):
    import netCDF4

    path = tmp_path / "traj.nc"
    with netCDF4.Dataset(path, "w") as nc:
        nc.createDimension("time", 3)
        nc.createVariable("pressure", "f8", ("time",))[:] = [0.0, 100.0, 200.0]
        nc.createVariable("temperature", "f8", ("time",))[:] = [10.0, 9.0, 8.0]
        nc.setncattr("latitude", value)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.exceptions.MissingLatitudeWarning)
        ds = ctdkit.read(path)
    if expected is None:  # not a number: kept as text apart, never latitude = 'N45'
        assert "latitude" not in ds.attrs and ds.attrs["header_latitude"] == "N45"
        return
    assert ds.attrs["latitude"] == expected and isinstance(ds.attrs["latitude"], float)
    want = ctdkit.pressure_to_depth([200.0], expected)[0]  # depth at the file's latitude
    assert ds["depth"].values[-1] == pytest.approx(want, rel=1e-12)
