"""Sea-Bird .cnv loader on every real cnv in ../shared/data (values copied from the files' text)."""

import numpy as np
import pytest

import ctdkit
from ctdkit.exceptions import MissingLatitudeWarning
from ctdkit.io.seabird import T68_FACTOR, classify_channel

T68 = 1.0 / T68_FACTOR

# file -> (samples from MANIFEST.md, {variable: (first data line value, last data line value)})
# values copied from the first and last data line of each file (conversions applied as noted)
EXPECTED = {
    "CTD_with_sigma_e00.cnv": (
        199,
        {
            "pressure": (2.0, 200.0),
            "temperature": (19.7225 * T68, 10.3344 * T68),
            "temperature_2": (19.7238 * T68, 10.3296 * T68),
            "conductivity": (4.575058, 3.753002),
        },
    ),
    "BED0302.CNV": (
        773,
        {
            "pressure": (163.899, -0.283),
            "depth": (162.504, -0.281),
            "temperature": (99.0 * T68, 14.3172 * T68),
            "salinity": (99.0, 1.8496),
        },
    ),
    "ctd.cnv.gz": (
        181,
        {
            "pressure": (1.480, 44.141),
            "depth": (1.468, 43.778),
            "temperature": (14.2245 * T68, 2.9194 * T68),
            "salinity": (29.9210, 31.3928),
        },
    ),
    "d201211_0011.cnv.gz": (
        78,
        # c0mS/cm converted to S/m (x 0.1)
        {
            "pressure": (1.0, 78.0),
            "depth": (0.990, 77.189),
            "temperature": (-0.0155, 1.2639),
            "temperature_2": (-0.0104, 1.2667),
            "conductivity": (2.1489996, 2.7433155),
        },
    ),
    "dPIRX010.cnv": (
        1014,
        {
            "pressure": (1.0, 1014.0),
            "temperature": (27.4365, -19.3419),
            "temperature_2": (27.4433, 4.7171),
            "salinity_2": (35.7124, 34.6825),
        },
    ),
    "missing_whitespace.cnv": (
        2072,
        # c0uS/cm converted to S/m (x 1e-4)
        {
            "pressure": (0.083, 3.806),
            "temperature": (13.5596, 12.3770),
            "conductivity": (0.0143226160, 99.0),
            "depth": (0.082, 3.773),
        },
    ),
    "sta0860.cnv": (
        88,
        {
            "pressure": (3.0, 90.0),
            "temperature": (22.5007 * T68, 21.9259 * T68),
            "salinity": (35.4487, 35.4462),
        },
    ),
    "SBE19plus.cnv": (
        982,
        {
            "pressure": (-0.012, -0.012),
            "temperature": (25.3427, 26.1469),
            "conductivity": (0.089667, 0.091541),
        },
    ),
    "small.cnv.bz2": (
        11646,
        {"conductivity": (1.836344, 4.845226), "latitude": (28.84966, 28.85172)},
    ),
}


def _meta(df):
    return df.attrs or df._metadata  # python-ctd keeps its header in a private attribute


def _read(path, **kw):
    return ctdkit.read(path, **kw)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_cnv_values_match_file_text(shared_data, name):
    n, checks = EXPECTED[name]
    kw = {"latitude": 0.0} if name == "SBE19plus.cnv" else {}
    ds = _read(shared_data / "ctd" / name, **kw)
    assert ds.sizes["sample"] == n
    for var, (first, last) in checks.items():
        v = ds[var].values
        np.testing.assert_allclose([v[0], v[-1]], [first, last], rtol=1e-9, atol=1e-12)
    assert ds["temperature"].attrs["units"] == "degree_Celsius"
    ctdkit.validate_profile(ds)


def test_cnv_header_position_time_and_user_lines(shared_data):
    ds = _read(shared_data / "ctd" / "CTD_with_sigma_e00.cnv")
    # * NMEA Latitude = 39 16.23 N, * NMEA Longitude = 150 06.34 W
    assert ds.attrs["latitude"] == pytest.approx(39 + 16.23 / 60)
    assert ds.attrs["longitude"] == pytest.approx(-(150 + 6.34 / 60))
    # '# start_time = Jul 12 2013 12:59:29 [NMEA time, first data scan]': UTC, no shift
    assert ds.attrs["start_time"] == "2013-07-12T12:59:29Z"
    assert ds.attrs["system_utc"] == "Jul 12 2013 12:59:43"
    assert ds.attrs["station"] == "18" and ds.attrs["ship"] == "KM"
    assert ds.attrs["interval_unit"] == "decibars" and ds.attrs["interval"] == 1.0
    # latin-1 'sigma-\xe900' kept under an ascii-safe name, raw name in attrs
    assert ds["sigma_e00"].attrs["sbe_name"] == "sigma-é00"
    assert "sigma_e00_2" not in ds and "sigma_e11" in ds
    # duplicate 'scan' columns kept apart
    assert "scan" in ds and "scan_2" in ds
    assert "IPTS-68 converted to ITS-90" in ds.attrs["history"]


def test_cnv_depth_channel_is_never_called_pressure(shared_data):
    ds = _read(shared_data / "ctd" / "ctd.cnv.gz")
    # both pr [db] and depS [m]: two different variables (python-ctd indexes by one of them)
    assert ds["pressure"].values[0] == pytest.approx(1.480)
    assert ds["depth"].values[0] == pytest.approx(1.468)
    assert "depth from pressure" not in ds.attrs["history"]
    # 'Oct 15 1903' (2-digit-year bug in SeaSoft) is kept as written, not guessed;
    # an unlabelled '# start_time' with no NMEA/System UTC line is the instrument's
    # clock, of unknown time zone: no 'Z'
    assert ds.attrs["start_time"] == "1903-10-15T11:38:38"
    assert ds.attrs["start_time_source"].startswith("instrument clock")
    assert str(ds["time"].values[0]).startswith("1903-10-15T11:40:47")  # + timeS = 129 s
    # '** Latitude:  N44 41.056' user line
    assert ds.attrs["latitude"] == pytest.approx(44 + 41.056 / 60)
    assert ds.attrs["longitude"] == pytest.approx(-(63 + 38.633 / 60))


def test_cnv_pressure_only_without_latitude_warns(shared_data):
    with pytest.warns(MissingLatitudeWarning, match="assuming latitude 45.0"):
        ds = _read(shared_data / "ctd" / "SBE19plus.cnv")
    assert ds.attrs["depth_latitude_assumed"] == 45.0
    ds0 = _read(shared_data / "ctd" / "SBE19plus.cnv", latitude=10.0)
    expected = ctdkit.pressure_to_depth(ds0["pressure"].values, 10.0)
    np.testing.assert_allclose(ds0["depth"].values, expected)
    assert "latitude" in ds0.attrs and ds0.attrs["latitude"] == 10.0


def test_cnv_positional_user_latitude(shared_data):
    # '**   04 06.34 N' / '**   038 00.80 W': no key, recognised by their pattern
    ds = _read(shared_data / "ctd" / "dPIRX010.cnv")
    assert ds.attrs["latitude"] == pytest.approx(4 + 6.34 / 60)
    assert ds.attrs["longitude"] == pytest.approx(-(38 + 0.8 / 60))
    expected = ctdkit.pressure_to_depth(ds["pressure"].values, 4 + 6.34 / 60)
    np.testing.assert_allclose(ds["depth"].values, expected)


def test_cnv_fixed_width_fields_that_touch(shared_data):
    ds = _read(shared_data / "ctd" / "missing_whitespace.cnv")
    # line 437: '13.5181-218.764914' -> t090C 13.5181, c0uS/cm -218.764914
    i = 437 - 226  # *END* is line 225, first data line 226
    assert ds["temperature"].values[i] == pytest.approx(13.5181)
    assert ds["conductivity"].values[i] == pytest.approx(-218.764914e-4)
    # last line: sbeox0V = bad_flag -9.990e-29 -> NaN
    assert np.isnan(ds["sbeox0V"].values[-1])
    assert ds["conductivity"].attrs["sbe_units"] == "uS/cm"
    assert ds["conductivity"].attrs["units"] == "S m-1"


def test_cnv_variables_override_and_secondary(shared_data):
    ds = _read(shared_data / "ctd" / "dPIRX010.cnv", variables={"temperature": "t190C"})
    assert ds["temperature"].values[-1] == pytest.approx(4.7171)
    assert "t090C" in ds and ds["t090C"].values[-1] == pytest.approx(-19.3419)


def test_largest_cnv(shared_data):
    ds = _read(shared_data / "ctd" / "CTD-spiked-unfiltered.cnv.bz2")
    assert ds.sizes["sample"] == 71325
    assert ds["pressure"].values[[0, -1]] == pytest.approx([6.433, 7.937])
    assert ds["temperature"].values[[0, -1]] == pytest.approx([26.9647, 26.9742])
    assert ds.attrs["latitude"] == pytest.approx(-(17 + 58.71 / 60))
    assert float(ds["pressure"].max()) == pytest.approx(1036, abs=1)


@pytest.mark.parametrize(
    ("short", "long", "kind", "secondary", "factor"),
    [
        ("t090C", "Temperature [ITS-90, deg C]", "temperature", False, 1.0),
        ("t190C", "Temperature, 2 [ITS-90, deg C]", "temperature", True, 1.0),
        ("tv290C", "Temperature [ITS-90, deg C]", "temperature", False, 1.0),
        ("t068", "temperature, IPTS-68 [deg C]", "temperature", False, T68),
        ("prDM", "Pressure, Digiquartz [db]", "pressure", False, 1.0),
        ("prdE", "Pressure, Digiquartz [psi]", "pressure", False, 0.6894757),
        ("ptempC", "Pressure Temperature [ITS-90, deg C]", None, False, 1.0),
        ("depFM", "Depth [fresh water, m]", "depth", False, 1.0),
        ("depF", "depth, fresh water [m]", "depth", False, 1.0),
        ("c0mS/cm", "Conductivity [mS/cm]", "conductivity", False, 0.1),
        ("c1S/m", "Conductivity, 2 [S/m]", "conductivity", True, 1.0),
        ("sal11", "Salinity, Practical, 2 [PSU]", "salinity", True, 1.0),
        ("timeJ", "Julian Days", "time", False, 1.0),
        ("potemp090C", "Potential Temperature [ITS-90, deg C]", None, False, 1.0),
        ("flag", "flag", "flag", False, 1.0),
        ("T2-T190C", "Temperature Difference, 2 - 1 [ITS-90, deg C]", None, False, 1.0),
        ("c0uS/cm", "Conductivity [uS/cm]", "conductivity", False, 1e-4),
        ("t090F", "Temperature [ITS-90, deg F]", None, False, 1.0),
    ],
)
def test_classify_channel(short, long, kind, secondary, factor):
    c = classify_channel(0, short, long)
    assert (c.kind, c.secondary) == (kind, secondary)
    assert c.factor == pytest.approx(factor)


def test_psi_and_t68_conversion_recorded(tmp_path):
    text = (
        "* Sea-Bird SBE 9 Data File:\n* NMEA Latitude = 10 30.00 S\n"
        "# name 0 = prdE: Pressure, Strain Gauge [psi]\n"
        "# name 1 = t068C: Temperature [IPTS-68, deg C]\n"
        "# bad_flag = -9.990e-29\n*END*\n"
        "     14.504     20.0048\n     29.008 -9.990e-29\n"
    )
    p = tmp_path / "psi.cnv"
    p.write_text(text)
    ds = ctdkit.read(p)
    assert ds["pressure"].values == pytest.approx([14.504 * 0.6894757, 29.008 * 0.6894757])
    assert ds["temperature"].values[0] == pytest.approx(20.0048 / 1.00024)
    assert np.isnan(ds["temperature"].values[1])
    assert "psi to dbar" in ds.attrs["history"] and "T90 = T68 / 1.00024" in ds.attrs["history"]
    assert ds.attrs["latitude"] == -10.5


def test_compare_with_python_ctd(shared_data):
    """python-ctd (ctd.from_cnv) on the same files: what agrees and what differs."""
    ctd = pytest.importorskip("ctd")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        df = ctd.from_cnv(shared_data / "ctd" / "ctd.cnv.gz")
        ours = _read(shared_data / "ctd" / "ctd.cnv.gz")
        # python-ctd indexes by pressure ('Pressure [dbar]') and keeps depS as a column
        assert df.index.name == "Pressure [dbar]"
        np.testing.assert_allclose(df.index.values, ours["pressure"].values)
        np.testing.assert_allclose(df["depS"].values, ours["depth"].values)
        # it keeps IPTS-68 values; we convert to ITS-90
        np.testing.assert_allclose(df["t068"].values * T68, ours["temperature"].values)
        # it finds no position in '** Latitude: N44 41.056' user lines; we do
        assert _meta(df)["lat"] == (None, None, None)
        assert ours.attrs["latitude"] == pytest.approx(44.684267, abs=1e-6)
        # NMEA file: same position; its time is the NMEA header time, ours the first scan
        df3 = ctd.from_cnv(shared_data / "ctd" / "CTD_with_sigma_e00.cnv")
        ours3 = _read(shared_data / "ctd" / "CTD_with_sigma_e00.cnv")
        assert _meta(df3)["lat"] == pytest.approx(ours3.attrs["latitude"])
        assert _meta(df3)["lon"] == pytest.approx(ours3.attrs["longitude"])
        assert _meta(df3)["time"].isoformat() == "2013-07-12T12:59:28+00:00"
        assert ours3.attrs["nmea_utc"] == "Jul 12 2013  12:59:28"
        assert ours3.attrs["start_time"] == "2013-07-12T12:59:29Z"
        # c0uS/cm: python-ctd keeps uS/cm, we give S/m
        df4 = ctd.from_cnv(shared_data / "ctd" / "missing_whitespace.cnv")
        ours4 = _read(shared_data / "ctd" / "missing_whitespace.cnv")
        c_ctd = df4["c0uS/cm"].values * 1e-4
        c_ours = ours4["conductivity"].values
        differ = np.flatnonzero(~np.isclose(c_ctd, c_ours))
        # ... and on the two lines whose fields touch ('13.5181-218.764914', file lines 437
        # and 440) python-ctd shifts the columns: it reads OBS (4.2759) as conductivity
        assert differ.tolist() == [211, 214]
        assert c_ctd[211] == pytest.approx(4.2759e-4)
        assert c_ours[211] == pytest.approx(-218.764914e-4)
        df2 = ctd.from_cnv(shared_data / "ctd" / "dPIRX010.cnv")
        ours2 = _read(shared_data / "ctd" / "dPIRX010.cnv")
        np.testing.assert_allclose(df2["t090C"].values, ours2["temperature"].values)
        np.testing.assert_allclose(df2["t190C"].values, ours2["temperature_2"].values)


def test_cnv_unknown_mapping_lists_channels(shared_data):
    with pytest.raises(
        ctdkit.FileFormatError, match=r"no channel 'tX'; channels found: \['scan', 'timeS', 'pr'"
    ):
        _read(shared_data / "ctd" / "ctd.cnv.gz", variables={"temperature": "tX"})


_MUTATION_DATA = (
    "     1.000    20.0048     3.1000     7.5000\n     2.000    19.0046     3.2000     7.4000\n"
)


@pytest.mark.parametrize(
    "indices, what",
    [
        ((0, 1, 3, 4), "not 0…n-1"),  # a skipped index (issue 15: used to crash)
        ((0, 1, 1, 2), r"repeated \[1\]"),  # a repeated index (issue 19: dropped a channel)
        ((1, 2, 3, 4), "not 0…n-1"),  # 1-based (gapctd writes these)
        ((3, 2, 1, 0), "not 0…n-1"),  # out of order
    ],
)
def test_cnv_name_indices_by_rule_never_shift_a_channel(tmp_path, indices, what):
    names = [
        "prDM: Pressure, Digiquartz [db]",
        "t090C: Temperature [ITS-90, deg C]",
        "c0S/m: Conductivity [S/m]",
        "sbeox0ML/L: Oxygen, SBE 43 [ml/l]",
    ]
    header = "".join(f"# name {i} = {n}\n" for i, n in zip(indices, names, strict=True))
    p = tmp_path / "mutated.cnv"
    p.write_text(f"# nquan = 4\n{header}*END*\n{_MUTATION_DATA}")
    with pytest.warns(ctdkit.exceptions.FileHeaderWarning, match=what):
        ds = _read(p, latitude=45.0)
    # every channel kept, each under its own name with its own values and attributes
    assert ds["pressure"].values.tolist() == [1.0, 2.0]
    assert ds["temperature"].values.tolist() == [20.0048, 19.0046]
    assert ds["conductivity"].values.tolist() == [3.1, 3.2]
    assert ds["sbeox0ML_L"].values.tolist() == [7.5, 7.4]
    assert ds["sbeox0ML_L"].attrs["sbe_long_name"].startswith("Oxygen")
    assert ds["pressure"].attrs["sbe_name"] == "prDM"


def test_cnv_more_columns_than_names_is_refused_by_line(tmp_path):
    p = tmp_path / "short_header.cnv"
    p.write_text(
        "# name 0 = prDM: Pressure [db]\n# name 1 = t090C: Temperature [ITS-90, deg C]\n"
        f"# name 2 = c0S/m: Conductivity [S/m]\n*END*\n{_MUTATION_DATA}"
    )
    with pytest.raises(
        ctdkit.FileFormatError, match=r"short_header.cnv: line 5: found 4 fields, expected 3"
    ):
        _read(p, latitude=45.0)


def test_cnv_without_bad_flag_line_masks_the_seasoft_default(tmp_path):
    p = tmp_path / "nobadflag.cnv"
    p.write_text(
        "# name 0 = prDM: Pressure [db]\n# name 1 = t090C: Temperature [ITS-90, deg C]\n*END*\n"
        "      1.000    20.0048\n      2.000 -9.990e-29\n"
    )
    ds = _read(p, latitude=45.0)
    assert ds["temperature"].values[0] == 20.0048 and np.isnan(ds["temperature"].values[1])


def test_cnv_empty_position_lines_are_absent_never_empty_text(tmp_path):
    p = tmp_path / "nolat.cnv"
    p.write_text(
        "** Latitude:\n** Longitude: \n** Station: 5\n# name 0 = prDM: Pressure [db]\n"
        "# name 1 = t090C: Temperature [ITS-90, deg C]\n*END*\n      1.000    20.0048\n"
    )
    ds = _read(p, latitude=45.0)
    assert "longitude" not in ds.attrs and ds.attrs["latitude"] == 45.0
    assert ds.attrs["station"] == "5" and "" not in ds.attrs.values()
