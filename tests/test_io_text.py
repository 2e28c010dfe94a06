"""CSV, .ctd (KEY = value + CSV), .wtr, XBT EDF, compression, bad files, CLI."""

import bz2
import gzip
import json
import zipfile

import numpy as np
import pytest

import ctdkit
from ctdkit.exceptions import FileFormatError


def test_ctd_text_with_key_value_header(shared_data):
    ds = ctdkit.read(shared_data / "ctd" / "d200321-001.ctd.gz")
    assert ds.sizes["sample"] == 1147  # MANIFEST: 1147 levels at 1 dbar
    # first/last lines: '1, -1.1999, 28.4279, ...' and '1147, -0.1399, 34.8971, ...'
    assert ds["pressure"].values[[0, -1]].tolist() == [1.0, 1147.0]
    assert ds["temperature"].values[[0, -1]].tolist() == [-1.1999, -0.1399]
    assert ds["salinity"].values[-1] == 34.8971
    # 'LATITUDE (N)= 71.391', 'LONGITUDE (W)= 134.001'
    assert ds.attrs["latitude"] == 71.391 and ds.attrs["longitude"] == -134.001
    assert ds.attrs["castno"] == "1" and ds.attrs["title"] == "CTD"
    np.testing.assert_allclose(ds["depth"], ctdkit.pressure_to_depth(ds["pressure"], 71.391))
    assert ds["Oxygen"].attrs["source_units"] == "ML/L"


def test_wtr(shared_data):
    ds = ctdkit.read(shared_data / "lake" / "Sparkling.daily.wtr")
    assert ds["temperature"].dims == ("cast", "depth")
    assert dict(ds.sizes) == {"cast": 200, "depth": 20}  # MANIFEST: 200 daily x 20 (0-18 m)
    assert ds["depth"].values[[0, 1, -1]].tolist() == [0.0, 0.5, 18.0]
    # first line: '2009-05-02 10:00:00  6.555  6.5285 ... 4.605'
    assert ds["temperature"].values[0, [0, 1, -1]].tolist() == [6.555, 6.5285, 4.605]
    assert str(ds["time"].values[0]) == "2009-05-02T10:00:00.000000000"
    assert str(ds["time"].values[-1])[:10] == "2009-11-17"
    b = ds.isel(cast=0)
    ctdkit.validate_profile(b)


def test_wtr_na_and_bad_header(tmp_path):
    p = tmp_path / "lake.wtr"
    p.write_text("datetime\twtr_1\twtr_0\n2020-01-01 00:00\t5.0\tNA\n2020-01-02 00:00\t4.5\t6\n")
    ds = ctdkit.read(p)
    assert ds["depth"].values.tolist() == [0.0, 1.0]  # sorted by sensor depth
    assert np.isnan(ds["temperature"].values[0, 0]) and ds["temperature"].values[1, 0] == 6.0
    q = tmp_path / "bad.wtr"
    q.write_text("datetime\twtr_1\ttemp_x\n2020-01-01\t5\t6\n")
    with pytest.raises(FileFormatError, match=r"column 'temp_x': expected 'wtr_<depth"):
        ctdkit.read_wtr(q)


def test_xbt_edf(shared_data):
    ds = ctdkit.read(shared_data / "xbt" / "XBT.EDF")
    assert ds.sizes["sample"] == 730  # MANIFEST: 730 at 10 Hz, 0-460 m
    assert ds["temperature"].values[0] == 23.21 and ds["depth"].values[1] == 0.65
    assert ds.attrs["start_time"] == "2010-10-09T20:13:44Z"  # MM/DD/YYYY
    assert ds.attrs["latitude"] == pytest.approx(-(19 + 43.04883 / 60))


@pytest.mark.parametrize(
    "header",
    ["depth,temp", "Depth,Temperature", "DEPTH,T", "depth_m,temp", "Depth (m),Temp [degC]"],
)
def test_csv_aliases(tmp_path, header):
    p = tmp_path / "c.csv"
    p.write_text(f"{header}\n0,20\n5,18.5\n10,12\n")
    ds = ctdkit.read(p)
    assert ds["depth"].values.tolist() == [0.0, 5.0, 10.0]
    assert ds["temperature"].values.tolist() == [20.0, 18.5, 12.0]


def test_csv_pressure_latitude_and_mapping(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("time,PRES,probe_T\n2020-01-01T00:00:00,0,20\n2020-01-01T00:00:01,100,18\n")
    with pytest.raises(FileFormatError, match=r"no temperature column.*'probe_T'"):
        ctdkit.read(p)
    ds = ctdkit.read(p, variables={"temperature": "probe_T"}, latitude=30.0)
    assert ds["depth"].values[1] == pytest.approx(float(ctdkit.pressure_to_depth(100.0, 30.0)))
    assert ds.attrs["start_time"] == "2020-01-01T00:00:00Z"
    with pytest.warns(ctdkit.exceptions.MissingLatitudeWarning, match="45.0"):
        ctdkit.read(p, variables={"temperature": "probe_T"})
    with pytest.raises(FileFormatError, match=r"no column 'nope'"):
        ctdkit.read(p, variables={"temperature": "nope"})


@pytest.mark.parametrize("kind", ["gz", "bz2", "zip"])
def test_compressed(tmp_path, kind):
    text = b"depth,temp\n0,20\n1,19\n"
    p = tmp_path / f"c.csv.{kind}"
    if kind == "gz":
        p.write_bytes(gzip.compress(text))
    elif kind == "bz2":
        p.write_bytes(bz2.compress(text))
    else:
        with zipfile.ZipFile(p, "w") as zf:
            zf.writestr("c.csv", text)
    assert ctdkit.read(p)["temperature"].values.tolist() == [20.0, 19.0]


def test_compressed_netcdf(shared_data, tmp_path):
    p = tmp_path / "argo.nc.gz"
    p.write_bytes(gzip.compress((shared_data / "argo" / "D4901079_007.nc").read_bytes()))
    assert ctdkit.read(p).sizes["sample"] == 72


CNV_HEAD = (
    "* Sea-Bird SBE 9 Data File:\n# name 0 = prDM: Pressure [db]\n"
    "# name 1 = t090C: Temperature [ITS-90, deg C]\n"
)


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", r"empty file \(0 bytes\)"),
        (b"   \n\n", "only whitespace"),
        (bytes(range(256)) * 8, "binary content"),
        (CNV_HEAD.encode() + b"     1.0  20.0\n", r"truncated header: no '\*END\*'"),
        (CNV_HEAD.encode() + b"*END*\n", r"no data lines after \*END\* \(line 4\)"),
        (
            CNV_HEAD.encode() + b"*END*\n 1.0 20.0\n 2.0 abc\n",
            r"line 6, field 2: non-numeric value 'abc'",
        ),
        (
            CNV_HEAD.encode() + b"*END*\n 1.0 20.0\n 2.0 19.0 3.0\n",
            r"line 6: found 3 fields, expected 2",
        ),
        (
            b"* Sea-Bird\n# name 0 = prDM: Pressure [db]\n"
            b"# name 1 = sal00: Salinity [PSU]\n*END*\n1 2\n",
            r"no temperature channel; channels found: \['prDM', 'sal00'\]",
        ),
        (b"depth,temp\n0,20\n1\n", r"line 3: found 1 fields, expected 2"),
        (b"depth,temp\n0,20\n1,x\n2,5\n", r"line 3, column 'temp': non-numeric value 'x'"),
        (b"depth,salt\n0,20\n1,21\n", r"no temperature column; columns found: \['depth', 'salt'\]"),
        (b"just some words\nand more\n", "no table found"),
        (b"depth,temp\n", r"no data lines after the header \(line 1\)"),
        (b"datetime\twtr_0\n2020-01-01\tabc\n", r"line 2, field 1: non-numeric value 'abc'"),
    ],
)
def test_bad_files(tmp_path, content, match):
    p = tmp_path / "bad.cnv"
    p.write_bytes(content)
    with pytest.raises(FileFormatError, match=match) as info:
        ctdkit.read(p)
    assert str(p) in str(info.value)
    assert isinstance(info.value, ValueError)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        ctdkit.read(tmp_path / "nope.cnv")


def test_bad_format_choice(tmp_path):
    with pytest.raises(ValueError, match="format must be one of 'cnv'"):
        ctdkit.read(tmp_path / "x", format="xls")


def test_cli_read_real_files(run_cli, shared_data):
    r = run_cli("read", shared_data / "ctd" / "dPIRX010.cnv", "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["samples"] == 1014 and info["metadata"]["latitude"] == pytest.approx(4.10567)
    r = run_cli("read", shared_data / "argo" / "D4902337_219.nc", "--cast", "1", "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["samples"] == 501 and info["casts"] == 1
    # cast 1 is the near-surface profile: its own position and time become metadata
    assert info["metadata"]["latitude"] == pytest.approx(44.26, abs=0.01)
    assert info["metadata"]["start_time"].startswith("2021-06-2")
    r = run_cli("read", shared_data / "argo" / "D4902337_219.nc", "--cast", "2")
    assert r.returncode == 1 and "--cast must be in 0…1; found 2" in r.stderr
    r = run_cli("read", shared_data / "ctd" / "SBE19plus.cnv", "--latitude", "20", "--json")
    assert r.returncode == 0 and "warning" not in r.stderr
    r = run_cli("read", shared_data / "ctd" / "SBE19plus.cnv")
    assert r.returncode == 0 and "MissingLatitudeWarning" in r.stderr


def test_cli_var_convert_and_errors(run_cli, tmp_path):
    src = tmp_path / "c.csv"
    src.write_text("z,probe\n0,20\n1,19\n")
    out = tmp_path / "out.nc"
    r = run_cli("convert", src, out, "--var", "depth=z", "--var", "temperature=probe")
    assert r.returncode == 0, r.stderr
    assert ctdkit.read(out)["temperature"].values.tolist() == [20.0, 19.0]
    r = run_cli("read", src)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no temperature column" in lines[0] and "Traceback" not in r.stderr
    bad = tmp_path / "empty.cnv"
    bad.write_bytes(b"")
    r = run_cli("read", bad)
    assert r.returncode == 1 and "empty file" in r.stderr


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_finite = st.floats(-2.0, 35.0, allow_nan=False, width=32)


@settings(max_examples=25, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, 5000, allow_nan=False, width=32), _finite), min_size=1, max_size=30
    )
)
def test_csv_values_round_trip_exactly(tmp_path_factory, rows):
    p = tmp_path_factory.mktemp("h") / "c.csv"
    p.write_text("depth,temp\n" + "".join(f"{z!r},{t!r}\n" for z, t in rows))
    ds = ctdkit.read(p)
    assert ds["depth"].values.tolist() == [z for z, _ in rows]
    assert ds["temperature"].values.tolist() == [t for _, t in rows]


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(_finite, _finite), min_size=1, max_size=20), st.integers(0, 4))
def test_cnv_fixed_width_equals_spaced(tmp_path_factory, rows, squeeze):
    """A cnv written with %11.4f fields parses the same whether or not the fields touch."""
    head = (
        "* Sea-Bird SBE 9 Data File:\n# name 0 = t090C: Temperature [ITS-90, deg C]\n"
        "# name 1 = depSM: Depth [salt water, m]\n*END*\n"
    )
    # depth x 10**squeeze fills all 11 characters from 100000 on, so the fields touch
    fields = [(f"{t:11.4f}", f"{abs(z) * 10**squeeze:11.4f}") for z, t in rows]
    p = tmp_path_factory.mktemp("h") / "c.cnv"
    p.write_text(head + "".join(a + b + "\n" for a, b in fields))
    ds = ctdkit.read(p)
    assert ds["temperature"].values.tolist() == [float(a) for a, _ in fields]
    assert ds["depth"].values.tolist() == [float(b) for _, b in fields]


def test_detect_format_and_override(shared_data, tmp_path):
    from ctdkit.io import detect_format

    assert detect_format(shared_data / "ctd" / "small.cnv.bz2") == "cnv"
    assert detect_format(shared_data / "ctd" / "d200321-001.ctd.gz") == "csv"
    assert detect_format(shared_data / "argo" / "D4901079_007.nc") == "netcdf"
    assert detect_format(shared_data / "lake" / "Sparkling.daily.wtr") == "wtr"
    assert detect_format(shared_data / "xbt" / "XBT.EDF") == "edf"
    p = tmp_path / "cast.dat"
    p.write_text("depth temp\n0 20\n1 19\n")  # whitespace-separated, unknown extension
    assert ctdkit.read(p, format="csv")["temperature"].values.tolist() == [20.0, 19.0]


def test_bad_archives(tmp_path):
    p = tmp_path / "two.zip"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("a.csv", "depth,temp\n0,1\n")
        zf.writestr("b.csv", "depth,temp\n0,1\n")
    with pytest.raises(FileFormatError, match=r"exactly one file; found \['a.csv', 'b.csv'\]"):
        ctdkit.read(p)
    q = tmp_path / "cut.cnv.gz"
    q.write_bytes(gzip.compress(b"depth,temp\n0,1\n" * 100)[:40])
    with pytest.raises(FileFormatError, match="damaged compressed file"):
        ctdkit.read(q)
    r = tmp_path / "fake.nc"
    r.write_bytes(b"CDF\x01" + b"\x00" * 10)
    with pytest.raises(FileFormatError, match="not a readable netCDF file"):
        ctdkit.read(r)


@pytest.mark.parametrize("name", ["lake/Sparkling.bth", "t100/t100_data.csv"])
def test_non_cast_files_are_refused_clearly(shared_data, name):
    with pytest.raises(FileFormatError, match=r"no temperature column; columns found: \["):
        ctdkit.read(shared_data / name)


@pytest.mark.parametrize(
    "values, units, first",
    [
        ([1685041403.0, 1685041413.0], None, "2023-05-25T19:03:23"),  # unix seconds
        ([1685041403000.0, 1685041413000.0], None, "2023-05-25T19:03:23"),  # unix ms
        ([738000.5, 738000.6], None, "2020-07-28T12:00:00"),  # MATLAB datenum
        ([10.0, 20.0], "seconds since 2020-01-01", "2020-01-01T00:00:10"),
        ([1.5, 2.5], "days since 2020-01-01T00:00:00Z", "2020-01-02T12:00:00"),
        ([32.5, 32.6], "timeJ", "2021-02-01T12:00:00"),  # start_time 2021-…: Feb 1 12:00
        ([60.0, 70.0], "timeS", "2021-06-01T00:01:00"),
    ],
)
def test_numeric_time_columns_become_time(tmp_path, values, units, first):
    p = tmp_path / "log.csv"
    rows = "".join(f"{v!r},{k + 1.0},{20 - k}\n" for k, v in enumerate(values))
    p.write_text(f"start_time = 2021-06-01 00:00:00\nstamp,depth,temp\n{rows}")
    ds = ctdkit.read(p, variables={"time": "stamp"}, time_units=units)
    assert str(ds["time"].values[0]).startswith(first)
    assert ds["temperature"].values.tolist() == [20.0, 19.0]


def test_numeric_time_unit_unknown_or_unset_clock(tmp_path, run_cli):
    p = tmp_path / "log.csv"
    p.write_text("stamp,depth,temp\n10,1,20\n20,2,19\n")
    with pytest.raises(ctdkit.FileFormatError, match="cannot tell its unit.*--time-units"):
        ctdkit.read(p, variables={"time": "stamp"})
    # without --var time=…, an ambiguous numeric time column is kept as it is
    assert "stamp" in ctdkit.read(p) and "time" not in ctdkit.read(p)
    p.write_text("time,depth,temp\n1685041403,1,20\n0,2,19\n1685041423,3,18\n")
    ds = ctdkit.read(p)  # unix seconds told from the values; the 0 record is flagged
    assert ds["time_qc"].values.tolist() == [1, 4, 1]
    assert np.isnat(ds["time"].values[1]) and ds["depth"].values.tolist() == [1.0, 2.0, 3.0]
    r = run_cli("read", p, "--var", "time=time", "--time-units", "nope")
    assert r.returncode == 1 and "time_units 'nope' not understood" in r.stderr


@pytest.mark.parametrize(
    "date_column, dates, first",
    [
        ("Date (dd/mm/yyyy)", ("10/06/2023", "10/06/2023"), "2023-06-10"),  # named order
        ("Date (mm/dd/yy)", ("02/03/17", "02/03/17"), "2017-02-03"),
        ("Date", ("26/07/2018", "26/07/2018"), "2018-07-26"),  # a day above 12
        ("Date", ("07/26/2018", "07/26/2018"), "2018-07-26"),
        ("Date", ("10.06.2023", "10.06.2023"), "2023-06-10"),  # dots: day first
    ],
)
def test_date_and_time_of_day_columns_by_rule(tmp_path, date_column, dates, first):
    p = tmp_path / "log.csv"
    p.write_text(
        f"{date_column},Time,Depth,Temp\n{dates[0]},09:46:22,1,8.2\n{dates[1]},09:46:23,2,8.1\n"
    )
    ds = ctdkit.read(p)
    assert str(ds["time"].values[0]).startswith(f"{first}T09:46:22")


def test_ambiguous_dates_warn(tmp_path):
    p = tmp_path / "log.csv"
    p.write_text("Date,Time,Depth,Temp\n10/06/2023,09:46:22,1,8.2\n")
    with pytest.warns(ctdkit.exceptions.FileHeaderWarning, match="day/month or month/day"):
        ds = ctdkit.read(p)
    assert str(ds["time"].values[0]).startswith("2023-10-06")
