"""ctdkit.ocean: TEOS-10 variables through gsw, and de Boyer Montégut (2004) threshold MLDs.

Real-data checks: practical salinity from conductivity against the salinity Sea-Bird's own
software wrote in the same .cnv files (one in S/m, one in mS/cm); the density-threshold MLD on
the shared Argo profiles against a loop-by-loop implementation of the documented rule.
argopy (1.5.0, inspected) has no MLD function of its own, only ``reduce_profile`` to apply
one, so the oracle here is de Boyer Montégut et al. (2004)'s rule as they document it.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit import lake, ocean
from ctdkit.exceptions import ProfileSchemaError

ARGO = ["D1901584_124", "D2902269_009", "D4901079_007", "D4902337_219", "D4903224_012"]


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Argo QC notes are not the subject here
        return ctdkit.read(path)


@pytest.mark.parametrize(
    ("name", "p99"),
    [("dPIRX010.cnv", 2e-4), ("d201211_0011.cnv.gz", 2e-4), ("CTD_with_sigma_e00.cnv", 3e-3)],
)
def test_salinity_from_conductivity_matches_sea_bird(shared_data, name, p99):
    # Sea-Bird's sal00 is PSS-78 of the same C, T, p; CTD_with_sigma_e00 has a few levels in a
    # sharp gradient where SBE's own alignment differs, hence its looser 99th percentile
    ds = ctdkit.read(shared_data / "ctd" / name)
    out = ocean.derive(ds, salinity_from="conductivity", latitude=0.0, longitude=0.0)
    d = np.abs(out["practical_salinity"].values - ds["salinity"].values)
    ok = np.isfinite(d) & (ds["pressure"].values > 1)
    assert ok.sum() > 50
    assert np.median(d[ok]) < 1e-4
    assert np.percentile(d[ok], 99) < p99
    assert "gsw.SP_from_C" in out["practical_salinity"].attrs["long_name"]


def test_conductivity_units_are_read_from_the_attribute():
    ds = ctdkit.make_profile(
        pressure=[0.0, 0.0], temperature=[15 / 1.00024] * 2, latitude=0.0, conductivity=[4.2914] * 2
    )
    ds.attrs["longitude"] = 0.0
    a = ocean.derive(ds, salinity_from="conductivity")["practical_salinity"].values
    ds["conductivity"] = ds["conductivity"] * 10
    ds["conductivity"].attrs["units"] = "mS/cm"
    b = ocean.derive(ds, salinity_from="conductivity")["practical_salinity"].values
    np.testing.assert_allclose(a, b)
    assert a[0] == pytest.approx(35.0, abs=1e-4)  # PSS-78: C(35, 15 °C IPTS-68, 0) = 42.914 mS/cm
    ds["conductivity"].attrs["units"] = "furlongs"
    with pytest.raises(ValueError, match="furlongs"):
        ocean.derive(ds, salinity_from="conductivity")


def test_derive_on_argo_adds_cf_variables_and_history(shared_data):
    ds = _read(shared_data / "argo" / "D4902337_219.nc")
    out = ocean.derive(ds)
    for name, attrs in ocean.DERIVED.items():
        if name == "practical_salinity":
            continue
        assert out[name].attrs["standard_name"] == attrs["standard_name"]
    assert out["n_squared"].dims == ("cast", "sample_interface")
    assert "gsw" in out.attrs["history"].splitlines()[-1]
    sa = out["absolute_salinity"].values
    ok = np.isfinite(sa)
    # S_A - S_P: the TEOS-10 anomaly is ~0.16-0.2 g/kg in the open ocean
    dsa = sa[ok] - ds["salinity"].values[ok]
    assert 0.1 < np.median(dsa) < 0.25
    # stable ocean: N2 mostly positive, sigma0 increases with depth overall
    n2 = out["n_squared"].values
    assert np.nanmean(n2 > 0) > 0.8


def test_missing_inputs_are_named():
    ds = ctdkit.make_profile(
        pressure=[0.0, 10.0], temperature=[15.0, 14.0], salinity=[35, 35], latitude=10.0
    )
    with pytest.raises(ValueError, match="longitude"):
        ocean.derive(ds)
    ds2 = ctdkit.make_profile(depth=[0.0, 10.0], temperature=[15.0, 14.0], latitude=10.0)
    with pytest.raises(ValueError, match="'salinity' or 'conductivity'.*freshwater=True"):
        ocean.derive(ds2, longitude=0.0)


@pytest.mark.filterwarnings("ignore::ctdkit.exceptions.CtdkitWarning")
def test_errors_about_a_read_file_name_it(shared_data):
    """A Dataset read from a file: derive/mixed_layer/lake_descriptors errors start with it."""
    path = shared_data / "ctd" / "SBE19plus.cnv"  # no position in the header
    ds = ctdkit.read(path)
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: derive needs the cast's lat"):
        ocean.derive(ds)
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}: .*--freshwater"):
        ocean.mixed_layer(ds, criterion="density")
    with pytest.raises(ProfileSchemaError, match=rf"^{re.escape(str(path))}: .*'nosuch'"):
        ctdkit.lake.lake_descriptors(ds, variable="nosuch")
    bare = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[10.0, 9.0])  # no file: no prefix
    with pytest.raises(ProfileSchemaError, match=r"^profile has no variable 'nosuch'"):
        ctdkit.lake.lake_descriptors(bare, variable="nosuch")


def test_freshwater_derive_on_the_lake_chain(shared_data):
    ds = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    out = ocean.derive(ds, freshwater=True)
    assert np.all(out["absolute_salinity"].values == 0)
    t = ds["temperature"].values
    # sigma0 is the 0-dbar density of the potential temperature: within 5e-4 kg/m3 at <= 18 m
    np.testing.assert_allclose(out["sigma0"].values + 1000, ocean.freshwater_density(t), atol=5e-4)
    # in situ, 18 m of water adds ~0.09 kg/m3 (compressibility 4.6e-4 per dbar)
    excess = out["density"].values - ocean.freshwater_density(t)
    assert 0.07 < excess[:, -1].min() and excess[:, -1].max() < 0.1
    assert "45°N" in out["n_squared"].attrs["comment"]
    # N2 sits between the sensors: its depth and pressure say what they are
    zi = out["depth_interface"]
    assert zi.attrs["units"] == "m" and zi.attrs["positive"] == "down"
    np.testing.assert_allclose(zi.values[:3], [0.25, 0.75, 1.25])
    assert out["pressure_interface"].attrs["standard_name"] == "sea_water_pressure"


def test_freshwater_on_sea_water_warns():
    """freshwater=True on an S = 35 cast silently gave σ0 of fresh water; now it says so."""
    ds = ctdkit.make_profile(
        depth=[0.0, 10.0, 20.0], temperature=[15.0, 14.0, 10.0], salinity=[35.0] * 3
    )
    with pytest.warns(ctdkit.exceptions.CtdkitWarning, match=r"median salinity 35, sea water"):
        out = ocean.derive(ds, freshwater=True)
    assert np.all(out["absolute_salinity"].values == 0)
    lake_water = ctdkit.make_profile(depth=[0.0, 10.0], temperature=[15.0, 8.0], salinity=[0.2] * 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ocean.derive(lake_water, freshwater=True)  # fresh: no warning


def test_freshwater_equations_differ_by_a_near_constant_offset():
    t = np.linspace(0, 30, 61)
    mm = ocean.freshwater_density(t, method="martin_mccutcheon")
    teos = ocean.freshwater_density(t)
    diff = mm - teos
    assert 0.02 < diff.min() and diff.max() < 0.03
    np.testing.assert_allclose(mm, lake.water_density(t))
    assert abs(t[np.argmax(teos)] - 4.0) <= 0.5 and abs(t[np.argmax(mm)] - 4.0) <= 0.5


# ------------------------------------------------------------------ MLD


def _oracle_mld(z, v, thr, zref=10.0, tol=5.0, absolute=False):
    """de Boyer Montégut et al. (2004) threshold MLD, level by level, as they describe it."""
    ok = np.isfinite(z) & np.isfinite(v)
    z, v = z[ok], v[ok]
    order = np.argsort(z)
    z, v = z[order], v[order]
    if z.size == 0:
        return np.nan
    if z[0] <= zref <= z[-1]:
        z0, v0 = zref, float(np.interp(zref, z, v))
    elif zref < z[0] <= zref + tol:
        z0, v0 = z[0], v[0]
    else:
        return np.nan
    prev_z, prev_d = z0, -thr
    for zk, vk in zip(z, v, strict=True):
        if zk <= z0:
            continue
        dk = (abs(vk - v0) if absolute else vk - v0) - thr
        if dk >= 0:
            return prev_z + (zk - prev_z) * (-prev_d) / (dk - prev_d)
        prev_z, prev_d = zk, dk
    return np.nan


@pytest.mark.parametrize("name", ARGO)
def test_density_mld_on_argo_matches_documented_rule(shared_data, name):
    ds = _read(shared_data / "argo" / f"{name}.nc")
    mld = ocean.mixed_layer(ds)
    sig = ocean.derive(ds)["sigma0"].values
    z = ds["depth"].values
    for i in range(ds.sizes["cast"]):
        want = _oracle_mld(z[i], sig[i], 0.03)
        np.testing.assert_allclose(mld.values[i], want, rtol=1e-12, atol=1e-9)
        assert np.isfinite(want)
    assert mld.attrs["units"] == "m" and "0.03" in mld.attrs["criterion"]


def test_first_level_below_reference_gets_an_mld(shared_data):
    # the issue: ctdkit.mixed_layer_depth is NaN when the first valid level is below 10 m
    ds = _read(shared_data / "argo" / "D4903224_012.nc").isel(cast=0)
    z, t = ds["depth"].values, ds["temperature"].values
    full = float(ocean.mld_temperature(z, t).depth)
    deep = np.where(z > 11.0, t, np.nan)  # drop the levels above 11 m (first: 11.9 m)
    assert np.isnan(ctdkit.mixed_layer_depth(z, deep))
    res = ocean.mld_temperature(z, deep)
    assert bool(res.shallow_reference) and float(res.reference_depth) == pytest.approx(11.89, 0.01)
    assert abs(float(res.depth) - full) < 5.0  # a 54-65 m mixed layer barely moves
    too_deep = np.where(z > 16.0, t, np.nan)
    assert np.isnan(ocean.mld_temperature(z, too_deep).depth)


def test_temperature_mld_equals_existing_when_the_reference_is_sampled():
    rng = np.random.default_rng(5)
    z = np.arange(0.0, 300.0, 2.0)
    h = rng.uniform(15, 150, (40, 1))
    t = 20 - 0.05 * np.clip(z - h, 0, None) + rng.normal(0, 0.002, (40, z.size))
    np.testing.assert_allclose(ocean.mld_temperature(z, t).depth, ctdkit.mixed_layer_depth(z, t))


@settings(max_examples=40, deadline=None)
@given(k=st.integers(0, 60), g=st.floats(0.001, 0.05), dz=st.sampled_from([1.0, 2.0, 5.0]))
def test_density_mld_of_a_linear_pycnocline(k, g, dz):
    # sigma0 uniform to a level h >= 10 m, then increasing by g per metre: MLD = h + 0.03 / g
    # exactly (linear interpolation is exact when the kink is on a level)
    h = 10.0 + k * dz
    z = np.arange(0.0, h + 0.03 / g + 4 * dz + 1, dz)
    s = 25.0 + g * np.clip(z - h, 0, None)
    res = ocean.mld_density(z, s)
    assert float(res.depth) == pytest.approx(h + 0.03 / g, abs=dz * 1e-9 + 1e-9)


def test_mld_errors():
    with pytest.raises(ValueError, match="threshold"):
        ocean.mld_density([0, 1], [25, 26], threshold=-1)
    with pytest.raises(ValueError, match="criterion"):
        ocean.mixed_layer(ctdkit.make_profile(depth=[0, 1], temperature=[1, 2]), criterion="x")


def test_mixed_layer_refuses_a_raw_cast_with_two_legs(shared_data):
    """SBE19plus.cnv goes down 22 m and back up: was 10.06 m, from both legs sorted together
    (down leg 11.54 m, up leg 11.01 m); now an error that says to pass one leg."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(shared_data / "ctd" / "SBE19plus.cnv", latitude=40.0)
    with pytest.raises(ValueError, match=r"SBE19plus.cnv: mixed_layer: .*down 22.4 m and back up"):
        ocean.mixed_layer(ds, criterion="temperature")
    down = ocean.mixed_layer(ctdkit.select_leg(ds, "down"), criterion="temperature")
    assert float(down) == pytest.approx(11.54, abs=0.01)
    # a surface soak (down 3 m, up 2.5 m) before the descent is one leg, not two
    z = np.r_[np.linspace(0, 3, 10), np.linspace(3, 0.5, 10), np.linspace(0.5, 60, 120)]
    soak = ctdkit.make_profile(depth=z, temperature=np.where(z < 25, 18.0, 18 - 0.1 * (z - 25)))
    assert float(ocean.mixed_layer(soak, criterion="temperature")) == pytest.approx(27.0, abs=0.1)
