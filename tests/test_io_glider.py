"""Glider netCDF (IOOS DAC, OG1, Seaglider, OOI) split into yos, each a leg, as read_slocum does."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

import ctdkit
from ctdkit.io.netcdf import is_glider


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.exceptions.CtdkitWarning)
        return ctdkit.read(path)


def _trajectory(tmp_path, attrs, seed=0):
    rng = np.random.default_rng(seed)
    one = np.r_[np.linspace(0, 50, 100), np.linspace(50, 0, 100)]
    z = np.tile(one, 3) + rng.normal(0, 0.05, 600)
    t = np.datetime64("2024-01-01") + np.arange(600) * np.timedelta64(10, "s")
    ds = xr.Dataset(
        {
            "temperature": (("time",), 20 - 0.2 * z, {"standard_name": "sea_water_temperature"}),
            "depth": (("time",), z, {"standard_name": "depth", "units": "m"}),
        },
        coords={"time": t},
        attrs=attrs,
    )
    path = tmp_path / "traj.nc"
    ds.to_netcdf(path)
    return path


@pytest.mark.parametrize(
    "attrs",
    [{"platform": "glider"}, {"platform_type": "Slocum Glider"}, {"glider_name": "unit_191"}],
)
def test_glider_trajectory_yos_are_legs(tmp_path, attrs):
    ds = _read(_trajectory(tmp_path, {"featureType": "trajectory", **attrs}))
    assert ds["leg_direction"].values.tolist() == ["down", "up"] * 3
    assert "split_legs" in ds.attrs["history"]


def test_other_trajectory_is_not_split(tmp_path):
    ds = _read(_trajectory(tmp_path, {"featureType": "trajectory", "platform": "AUV"}))
    assert "leg" not in ds and not is_glider(ds.attrs)


# (file, yos expected) on real files: zoo and ../shared/data/glider
ZOO = {
    # OOI delayed: two recorded dives; the climb between them was not recorded (depth NaN)
    "zoo/glider/oceglider_ga_538-20151124T1730-delayed.nc": ["down", "up", "down"],
    # held back (tests/test_io_zoo.py HELD_BACK): one dive and climb to 819 m
    "zoo/glider/seagliderOG1_p0050003_20080606.nc": ["down", "up"],
    "glider/p5420304.nc": ["down", "up"],
}


@pytest.mark.parametrize("rel", list(ZOO))
def test_real_glider_netcdf_yos(shared_data, rel):
    ds = _read(shared_data / rel)
    assert ds["leg_direction"].values.tolist() == ZOO[rel]


#: file -> (legs, smallest agreement of the leg direction with the file's own
#: profile_direction on labelled samples: measured 0.9937 and 0.9308)
PYGLIDER = {"glider/dfo-eva035-20190718.nc": (24, 0.99), "glider/voto_nrt.nc": (132, 0.93)}


@pytest.mark.parametrize("rel", list(PYGLIDER))
def test_yos_agree_with_the_files_profile_direction(shared_data, rel):
    n_legs, agree = PYGLIDER[rel]
    ds = _read(shared_data / rel)
    directions = ds["leg_direction"].values
    assert len(directions) == n_legs
    assert (directions[::2] == "down").all() and (directions[1::2] == "up").all()
    leg = ds["leg"].values
    ours = np.where(directions == "down", 1, -1)[leg[leg >= 0]]
    theirs = ds["profile_direction"].values[leg >= 0]
    known = np.isfinite(theirs) & (theirs != 0)
    assert (ours[known] == theirs[known]).mean() >= agree
