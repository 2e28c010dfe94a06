"""Moored records (temperature against time, no depth or pressure) read as time series.

The class rule: a file with a temperature and sample times but no depth or
pressure channel is a time series along ``time`` with a scalar nominal
``depth`` (from the header, else NaN saying it is unknown); the real files
(SBE 56, RBRsolo) are in test_io_zoo.py.
"""

from __future__ import annotations

import numpy as np
import pytest

import ctdkit
from ctdkit.exceptions import FileFormatError
from ctdkit.io import is_time_series
from ctdkit.io._finish import nominal_depth

CNV = """* Sea-Bird SBE56 Data File:
** {key}: {value}
** Bottom Depth: 5116
# nquan = 2
# name 0 = timeS: Time, Elapsed [seconds]
# name 1 = t090C: Temperature [ITS-90, deg C]
# start_time = Apr 30 2018 14:00:00
# bad_flag = -9.990e-29
*END*
      0.000     4.4944
    300.000     4.4623
    600.000 -9.990e-29
"""


def _cnv(tmp_path, key="Instrument depth", value="12.5 m"):
    p = tmp_path / "moored.cnv"
    p.write_text(CNV.format(key=key, value=value))
    return p


def test_cnv_without_depth_is_a_series_with_the_header_depth(tmp_path):
    ds = ctdkit.read(_cnv(tmp_path))
    assert is_time_series(ds) and ds.sizes["time"] == 3
    assert ds["time"].values.tolist() == [
        np.datetime64("2018-04-30T14:00:00", "ns").item(),
        np.datetime64("2018-04-30T14:05:00", "ns").item(),
        np.datetime64("2018-04-30T14:10:00", "ns").item(),
    ]
    np.testing.assert_array_equal(ds["temperature"].values, [4.4944, 4.4623, np.nan])
    assert ds["depth"].item() == 12.5  # the instrument depth, never the bottom depth
    assert "instrument_depth" in ds["depth"].attrs["comment"]
    assert ds["depth"].attrs["units"] == "m" and ds["depth"].attrs["positive"] == "down"


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("Depth (m)", "59", 59.0),
        ("Nominal depth", "30 meters", 30.0),
        ("Sounding depth", "62", None),  # water depth
        ("Depth", "about 30", None),  # not a number
    ],
)
def test_nominal_depth_rule(tmp_path, key, value, expected):
    ds = ctdkit.read(_cnv(tmp_path, key, value))
    if expected is None:
        assert np.isnan(ds["depth"].item()) and "unknown" in ds["depth"].attrs["comment"]
    else:
        assert ds["depth"].item() == expected


def test_depth_argument_sets_it_and_is_refused_for_a_profile(tmp_path):
    ds = ctdkit.read(_cnv(tmp_path), depth=40)
    assert ds["depth"].item() == 40.0 and "given by the caller" in ds["depth"].attrs["comment"]
    cast = tmp_path / "cast.csv"
    cast.write_text("Depth,Temp\n0,20.5\n1,20.1\n")
    with pytest.raises(ValueError, match="profile with its own depth"):
        ctdkit.read(cast, depth=3)
    with pytest.raises(ValueError, match="finite"):
        ctdkit.read(_cnv(tmp_path), depth=float("nan"))


def test_csv_logger_is_a_series_and_without_times_is_refused(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("Time,Temp\n2020-01-01 00:00,10.5\n2020-01-01 00:10,10.7\n")
    ds = ctdkit.read(log)
    assert is_time_series(ds) and ds["temperature"].values.tolist() == [10.5, 10.7]
    bare = tmp_path / "bare.csv"
    bare.write_text("x,Temp\n1,10.5\n2,10.7\n")
    with pytest.raises(FileFormatError, match="no depth or pressure.*no sample times") as err:
        ctdkit.read(bare)
    assert str(bare) in str(err.value)


def test_profile_functions_refuse_a_series_by_schema(tmp_path):
    ds = ctdkit.read(_cnv(tmp_path))
    with pytest.raises(ctdkit.exceptions.ProfileSchemaError, match="last dimension"):
        ctdkit.validate_profile(ds)


def test_nominal_depth_examples():
    assert nominal_depth({"mooring_depth": "100"}) == (100.0, "mooring_depth")
    assert nominal_depth({"water_depth": "100"}) is None


def test_cli_reads_converts_and_profile_commands_refuse_in_one_line(tmp_path, run_cli):
    src = _cnv(tmp_path, "Station", "A1")
    r = run_cli("read", src, "--depth", "47", "--json")
    assert r.returncode == 0, r.stderr
    assert '"vertical_dim": "time"' in r.stdout and '"depth_min_m": 47.0' in r.stdout
    # the record's first and last time (timeS 0 and 600 s after the start time)
    assert '"time_first": "2018-04-30T14:00:00"' in r.stdout
    assert '"time_last": "2018-04-30T14:10:00"' in r.stdout
    out = tmp_path / "out.nc"
    r = run_cli("convert", src, out, "--depth", "47")
    assert r.returncode == 0, r.stderr
    assert ctdkit.read(out)["depth"].item() == 47.0
    r = run_cli("fit", src)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "a time series" in lines[0] and "'ctdkit fit'" in lines[0]
    assert "Traceback" not in r.stderr


def test_profile_functions_refuse_a_series_saying_what_it_is(tmp_path):
    ds = ctdkit.read(_cnv(tmp_path))
    with pytest.raises(ctdkit.ProfileSchemaError, match="a time series at one depth"):
        ctdkit.fit_thermocline(ds)
