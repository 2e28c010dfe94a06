"""Every file of ../shared/data/zoo: read with values from the file's text, or refused by name.

HELD_BACK was chosen before any tuning on the zoo (2026-12-15, 01:40 UTC) and is
only run at the end: its figures are reported apart from the tuning set
(``pytest -k held_back``).
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import pytest

import ctdkit
from ctdkit.exceptions import FileFormatError, FileHeaderWarning
from ctdkit.io.seabird import T68_FACTOR

T68 = 1.0 / T68_FACTOR

#: Files kept back from tuning (the reader was not adjusted to them).
HELD_BACK = {
    "cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv",
    "cnv/odp_nafc_vla186_2023_014.pcnv",
    "cnv/us191_FR18_1_SBE21_PIRATA.cnv",
    "cnv/oceissues644_03dk_SBE19plus_IML2008.cnv",
    "cnv/imos_SBE39plus_example.cnv",
    "btl/mcappola_LMG1701_004.btl",
    "castaway/hyo2_11E101663_20120821_122817.csv",
    "slocum/electa-2023-143-00-050.sbd",
    "slocum/electa-2023-143-00-050.tbd",
    "glider/seagliderOG1_p0050003_20080606.nc",
}

# file -> (samples, {variable: (value on the first data line, value on the last)}),
# values copied from the file's text (IPTS-68 temperatures × 1/1.00024, psi × 0.6894757)
READ = {
    "cnv/ecofoci_ctd001.cnv": (67, {"temperature": (3.6086, 3.6096), "pressure": (1.0, 67.0)}),
    "cnv/gapctd_2021_06_24_0001_raw.cnv": (
        10618,
        {"temperature": (7.2583, 5.0283), "pressure": (-0.420, -0.364)},
    ),
    # '# name 1..7' (1-based): columns follow the lines, with a FileHeaderWarning
    "cnv/gapctd_SBE19plus_01908106_2023_06_19_0001.cnv": (
        11245,
        {"temperature": (5.4241, 5.4015), "pressure": (-0.132, -0.089), "ph": (6.685, 8.271)},
    ),
    "cnv/hyo2_007_201605262145_CTD-SB_CON_BIN_DER.cnv": (
        4583,
        {"temperature": (29.0575, 13.7699), "pressure": (1.0, 277.0), "depth": (0.994, 275.099)},
    ),
    "cnv/hyo2_ITF17019_SBE9_Solander.cnv": (
        30958,
        {"temperature": (27.1716, 26.4541), "pressure": (2.839, 0.514), "depth": (2.823, 0.511)},
    ),
    "cnv/hyo2_SBE19Plus_PCTSDSv_2013_192_183432.cnv": (
        261,
        {"temperature": (23.8309, 27.1163), "pressure": (-0.019, -0.021)},
    ),
    "cnv/hyo2_SBE_9_Block026WTransect1_Pisces.cnv": (
        10155,
        {"temperature": (19.9551, 19.9394), "pressure": (3.658, 4.211)},
    ),
    "cnv/hyo2_tan1802_094_SBE37_NIWA.cnv": (
        705,
        {"temperature": (1.3728, 0.3953), "pressure": (-0.439, -0.474), "depth": (-0.435, -0.469)},
    ),
    "cnv/imos_SBE16plus_example2.cnv": (
        22,
        {"temperature": (12.2532, 12.2741), "pressure": (29.666, 30.423), "depth": (29.42, 30.171)},
    ),
    "cnv/imos_SBE25plus_example.cnv": (
        10,
        {"temperature": (31.3914, 31.4245), "pressure": (0.239, 0.235)},
    ),
    "cnv/imos_SBE39plus_example.cnv": (
        8,
        {"temperature": (22.1976, 22.2784), "pressure": (-0.025, -0.022)},
    ),
    "cnv/imos_SBE9_example.cnv": (
        10,
        {"temperature": (26.6892, 26.6879), "pressure": (2.357, 2.284), "depth": (2.343, 2.271)},
    ),
    "cnv/mcappola_LMG1701_004.cnv": (
        2423,
        {"temperature": (2.6626, 2.6854), "pressure": (5.0, 2.0), "depth": (4.946, 1.977)},
    ),
    "cnv/oce_2021-01-13_alongbay_skb11_cast116_5028.cnv": (
        53,
        {"temperature": (4.6969, 5.2879), "pressure": (1.010, 53.506), "depth": (1.0, 53.0)},
    ),
    "cnv/oce_Alpha130-07.bin.cnv": (
        12,
        {"temperature": (12.0689 * T68, 6.6897 * T68), "depth": (1.0, 12.0)},
    ),
    "cnv/oceissues1457_new_SBE37SM.cnv": (
        34,
        {"temperature": (10.4696, 10.3100), "pressure": (98.168, 99.106)},
    ),
    # Fathom: channels from its <Columns> XML; -9.99e-29 (its <BadFlag>) is NaN
    "cnv/oceissues2328_fathom_SBE19plus.cnv": (
        614,
        {"temperature": (19.967, np.nan), "pressure": (0.0127, 0.0005363402448)},
    ),
    "cnv/oceissues644_03dk_SBE19plus_IML2008.cnv": (
        134,
        {"temperature": (14.5078, 14.5350), "depth": (0.054, 0.056)},
    ),
    # 135 whitespace-only data lines are not samples (python-ctd keeps them as NaN rows)
    "cnv/oceissues644_04dk_SBE19.cnv": (
        4442,
        {"temperature": (22.817 * T68, 22.8383 * T68), "pressure": (1.97, 0.298)},
    ),
    "cnv/odp_SBE37SMP-ODO-SDI12_03723671_2023_05_17_datcnv.cnv": (
        17861,
        {"temperature": (10.8557, 17.1778), "pressure": (-0.038, -0.109)},
    ),
    "cnv/odp_hakai_8_binAvg_SBE19plus_01907674_2024_04_11_0009.cnv": (
        479,
        {"temperature": (9.1733, 8.9794), "pressure": (1.0, 479.0), "depth": (0.991, 474.344)},
    ),
    "cnv/odp_nafc_cab041_2023_012.pcnv": (
        169,
        {"temperature": (15.128, -0.770), "pressure": (1.906690, 108.091528)},
    ),
    "cnv/odp_nafc_car031_2023_095.pcnv": (
        1513,
        {"temperature": (-0.1941, -0.6598), "pressure": (2.650, 164.471)},
    ),
    "cnv/odp_nafc_vla186_2023_014.pcnv": (
        836,
        {
            "temperature": (6.0598, 0.4131),
            "pressure": (4.107, 61.962),
            "depth": (4.072927, 61.439318),
        },
    ),
    "cnv/sbs_19plus_V2_CTD-processing_example.cnv": (
        3069,
        {"temperature": (20.4459, 20.1628), "pressure": (-0.105, -0.107)},
    ),
    "cnv/sbs_SBE19plus_01906398_cropped_binavg_upcast.cnv": (
        10,
        {"temperature": (23.0622, 26.3595), "pressure": (20.120, 2.007)},
    ),
    # depSM twice (# name 4 and 13): both kept, neither shifts a channel
    "cnv/sbs_WQR086CFACLWDB_SBE9_dupname.cnv": (
        6,
        {"temperature": (28.0831, 28.0926), "pressure": (1.006, 6.038), "depth": (0.998, 6.023)},
    ),
    "cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv": (
        143,
        {
            "temperature": (6.7204, 6.5257),
            "temperature_2": (6.7191, 6.5170),
            "pressure": (1.5, 72.5),
        },
    ),
    "cnv/us191_FR18_1_SBE21_PIRATA.cnv": (
        13766,
        {"temperature": (25.8289, 26.3727), "pressure": (0.0, 0.0)},
    ),
    "cnv/us191_ctdPostProcessing_test_FR26.cnv": (
        24,
        {"temperature": (24.7243, 24.6813), "pressure": (2.0, 25.0), "depth": (1.986, 24.856)},
    ),
    "other/ecofoci_CTD001.ros": (
        490,
        {"temperature": (3.6091, 3.6272), "pressure": (65.719, 4.216), "depth": (65.106, 4.178)},
    ),
    # CastAway: conductivity µS/cm × 1e-4 -> S/m; '% Cast time (UTC)' is start_time
    "castaway/hyo2_10G100412_20111106_203824.csv": (
        54,
        {
            "temperature": (16.345451354980469, 4.7429723739624023),
            "pressure": (0.15, 0.15),
            "conductivity": (46.623443603515625e-4, 59.206108093261719e-4),
        },
    ),
    "castaway/hyo2_11E101663_20120821_122817.csv": (
        75,
        {
            "temperature": (18.367191120250766, 11.398246010855853),
            "pressure": (0.15, 22.43599929608412),
            "depth": (0.14964919506734439, 22.356607253897842),
        },
    ),
    # .btl: one sample per bottle, (avg) rows; (sdev) rows as <name>_sdev
    "btl/ecofoci_ctd001.btl": (
        10,
        {
            "temperature": (3.6092, 3.6269),
            "pressure": (65.415, 3.948),
            "temperature_sdev": (0.0001, 0.0009),
        },
    ),
    "btl/mcappola_LMG1701_004.btl": (
        24,
        {
            "temperature": (1.3915, 2.6947),
            "pressure": (1214.706, 2.271),
            "depth": (1199.302, 2.249),
        },
    ),
    # T068C: IPTS-68 -> ITS-90; latin-1 'Sigma-é00'
    "btl/oceissues1681_001A001_SBE9_COR2019001.BTL": (
        24,
        {"temperature": (0.8335 * T68, 0.8304 * T68), "pressure": (65.012, 65.035)},
    ),
    "btl/oceissues1681_19666301_SBE25_BCD2019666.btl": (
        10,
        {"temperature": (0.8043 * T68, 6.6880 * T68), "pressure": (1.666, 141.538)},
    ),
    # Slocum (dbdreader; values as dbdreader decodes them, pressure bar × 10 -> dbar);
    # the .sbd flight file gives the GPS of its .tbd science partner
    "slocum/maria-997-2022-165-0-10.tbd": (
        332,
        {
            "temperature": (12.330900192260742, 13.389200210571289),
            "pressure": (0.28219999745488167, 3.2141000032424927),
        },
    ),
    "slocum/electa-2023-143-00-050.tbd": (
        409,
        {"temperature": (22.655000686645508, 22.645700454711914)},
    ),
    "slocum/electa-2023-143-00-050.sbd": (
        409,
        {
            "temperature": (22.655000686645508, 22.645700454711914),
            "pressure": (0.07029999978840351, 0.02940000034868717),
        },
    ),
    # SBE37 SeaTerm upload (no '# name'): T, C, P, S by its status lines; 3 non-data lines
    "cnv/ecofoci_sbe37_wpress.cnv": (
        5382,
        {
            "temperature": (4.4372, 3.6519),
            "pressure": (-0.094, 53.005),
            "salinity": (0.0015, 32.0652),
        },
    ),
    # IOS shell: channels and pad values from its tables
    "other/odp_ios_2015-018-0008.ctd": (
        249,
        {
            "temperature": (11.1290, 6.5440),
            "pressure": (3.0, 253.0),
            "salinity": (31.2291, 33.9128),
        },
    ),
    # other profilers, by the text-table rules
    "other/hyo2_aml_seacast_440_sample.csv": (  # [data] section; Date + Time columns joined
        4029,
        {"temperature": (25.362, 25.313), "pressure": (-0.11, -0.68)},
    ),
    "other/hyo2_oceanscience_PS118_3-1_down.asc": (  # '*scan# C[S/m] T[degC] P[dbar]'
        2388,
        {"temperature": (-0.764, -0.903), "pressure": (1.187, 584.594)},
    ),
    "other/hyo2_valeport_VL_80115_220908191353.vp2": (  # trailing tabs; mS/cm units row
        26,
        {"temperature": (23.81, 15.546), "pressure": (1.022, 13.507), "depth": (1.012, 13.363)},
    ),
    "other/oce_18HU20130507_00235_00001_ct1.csv": (  # WOCE exchange: ITS-68, FLAG_W 9
        1097,
        {"temperature": (9.8494 * T68, 4.2682 * T68), "pressure": (5.0, 1101.0)},
    ),
    "other/oce_saiv.txt": (319, {"temperature": (8.221, 2.391), "depth": (0.0, 0.0)}),
    "other/oceglider_sea019.54.gli.sub.100.gz": (  # SeaExplorer; Lat/Lon in ddmm.mmm
        91,
        {"temperature": (9.6, 9.3), "depth": (9.2, 10.8)},
    ),
    # RBR: sea pressure (absolute - 10.1325 dbar) is the pressure
    "rsk/guanlu129_066024_20190823_0915_CTD_Data.rsk": (
        6376,
        {
            "temperature": (15.954681396484375, 11.609283447265625),
            "pressure": (-0.16258907318115234, -0.33267688751220703),
        },
    ),
    # netCDF (values as netCDF4 decodes them; NaN = fill of the last level)
    "argo/argopydata_5900865_prof.nc": (
        80 * 71,
        {"temperature": (26.506000518798828, 2.7899999618530273), "pressure": (9.5, 1998.0)},
    ),
    "argo/argopydata_D6901929_001D.nc": (
        346,
        {"temperature": (10.111000061035156, 5.822999954223633), "pressure": (12.4, 1006.3)},
    ),
    "argo/argopydata_13857_prof.nc": (140 * 113, {"temperature": (22.235000610351562, np.nan)}),
    "argo/argopydata_2901780_prof.nc": (84 * 85, {"temperature": (20.638999938964844, np.nan)}),
    "argo/argopydata_3902131_Sprof.nc": (162 * 800, {"temperature": (28.41900062561035, np.nan)}),
    # the first record is all zero (sensors off): NaN, record_qc = 4
    "glider/oceglider_ga_538-20151124T1730-delayed.nc": (
        14155,
        {"temperature": (np.nan, 2.8255999088287354), "pressure": (np.nan, 978.030029296875)},
    ),
    "glider/seagliderOG1_p0050003_20080606.nc": (
        598,
        {"temperature": (11.254052299818227, 10.878903722499146)},
    ),
}

#: Moored records, temperature and time only (no depth or pressure channel): time series
#: along ``time`` with a scalar nominal ``depth`` (NaN: neither file gives it).
#: file -> (samples, {variable: (first, last)}, (first time, last time)), from the file's text.
SERIES = {
    # SBE56: timeJ 120.583333 … 121.013877 from '# start_time = Apr 30 2018' (day 1 = Jan 1)
    "cnv/ecofoci_sbe56_timeJ.cnv": (
        125,
        {"temperature": (4.4944, 6.2053), "timeJ": (120.583333, 121.013877), "scan": (1, 125)},
        (
            np.datetime64("2018-01-01") + np.timedelta64(round(119.583333 * 86400e6), "us"),
            np.datetime64("2018-01-01") + np.timedelta64(round(120.013877 * 86400e6), "us"),
        ),
    ),
    # RBRsolo T: tstamp 1361880000000 … 1361922238000 ms since 1970
    "rsk/oceissues562_sample.rsk": (
        4225,
        {"temperature": (16.484851354697582, 19.716570601776027)},
        (np.datetime64(1361880000000, "ms"), np.datetime64(1361922238000, "ms")),
    ),
}

#: Files without a temperature profile/series against depth or pressure: refused, by name.
REFUSED = {
    # Slocum segments whose science CTD logged nothing
    "slocum/01600001.ebd": "no sci_water_temp records in 01600001.ebd, 01600001.dbd",
    "slocum/01600001.dcd": "no sci_water_temp records in 01600001.ecd, 01600001.dcd",
    "slocum/01600001.dbd": "no sci_water_temp records in 01600001.ebd, 01600001.dbd",
    "slocum/01600001.ecd": "no sci_water_temp records in 01600001.ecd, 01600001.dcd",
    "slocum/maria-997-2022-164-7-17.sbd": "no sci_water_temp records",
}

#: Header repairs each file needs (a FileHeaderWarning each).
HEADER_WARNINGS = {
    "cnv/gapctd_SBE19plus_01908106_2023_06_19_0001.cnv": "not 0…n-1",
    "cnv/odp_nafc_car031_2023_095.pcnv": "'# nquan = 22' but 23 '# name' lines",
    "other/oce_saiv.txt": "'10/06/2023' can be day/month or month/day",
}


def _read(path, rel):
    expected = HEADER_WARNINGS.get(rel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.exceptions.MissingLatitudeWarning)
        warnings.simplefilter("ignore", ctdkit.exceptions.ImplausibleValueWarning)
        if expected:
            with pytest.warns(FileHeaderWarning, match=expected):
                return ctdkit.read(path)
        return ctdkit.read(path)


def _params(table, held_back):
    return [
        pytest.param(k, id=("held_back-" if k in HELD_BACK else "") + k)
        for k in table
        if (k in HELD_BACK) == held_back
    ]


def _check_read(zoo, rel):
    n, values = READ[rel]
    ds = _read(zoo / rel, rel)
    assert ds["temperature"].size == n
    for var, (first, last) in values.items():
        v = ds[var].values.ravel()
        np.testing.assert_allclose([v[0], v[-1]], [first, last], rtol=1e-7, atol=1e-12)
    for key in ("latitude", "longitude"):  # absent or a number, never ''
        assert key not in ds.attrs or isinstance(ds.attrs[key], float)
    with warnings.catch_warnings():  # Argo: temperature at levels without pressure
        warnings.simplefilter("ignore", ctdkit.exceptions.ImplausibleValueWarning)
        ctdkit.validate_profile(ds)


@pytest.fixture(scope="module")
def zoo(shared_data):
    return shared_data / "zoo"


@pytest.mark.parametrize("rel", _params(READ, False))
def test_zoo_reads(zoo, rel):
    _check_read(zoo, rel)


@pytest.mark.parametrize("rel", _params(READ, True))
def test_zoo_reads_held_back(zoo, rel):
    _check_read(zoo, rel)


@pytest.mark.parametrize("rel", list(SERIES))
def test_zoo_time_series(zoo, rel, tmp_path):
    n, values, (t0, t1) = SERIES[rel]
    ds = ctdkit.read(zoo / rel)
    assert ds["temperature"].dims == ("time",) and ds.sizes["time"] == n
    for var, (first, last) in values.items():
        v = ds[var].values
        np.testing.assert_allclose([v[0], v[-1]], [first, last], rtol=1e-12)
    # times to the microsecond (timeJ's 6 decimals resolve 0.0864 s)
    got = ds["time"].values[[0, -1]].astype("datetime64[us]")
    assert got.tolist() == [np.datetime64(t0, "us").item(), np.datetime64(t1, "us").item()]
    assert ds["depth"].ndim == 0 and np.isnan(ds["depth"].item())
    assert "unknown" in ds["depth"].attrs["comment"]
    ds = ctdkit.read(zoo / rel, depth=47.0)
    assert ds["depth"].item() == 47.0 and "depth=" in ds["depth"].attrs["comment"]
    out = tmp_path / "series.nc"
    ctdkit.write_netcdf(ds, out)
    assert ctdkit.read(out).identical(ds)


@pytest.mark.parametrize("rel", list(REFUSED))
def test_zoo_refused_by_name(zoo, rel):
    with pytest.raises(FileFormatError, match=REFUSED[rel]) as err:
        ctdkit.read(zoo / rel)
    assert str(zoo / rel) in str(err.value)


def test_zoo_table_covers_every_file(zoo):
    on_disk = {
        str(p.relative_to(zoo))
        for p in zoo.rglob("*")
        if p.is_file() and p.suffix not in (".md", ".tsv", ".cac")
    }
    assert on_disk == set(READ) | set(SERIES) | set(REFUSED)


def test_slocum_pair_has_gps_and_cache_is_found_or_named(zoo, tmp_path):
    ds = _read(zoo / "slocum/electa-2023-143-00-050.tbd", "")
    assert "gps_latitude" in ds and -90 <= ds.attrs["latitude"] <= 90
    assert (
        "sci_ctd41cp_timestamp" in ds.attrs["history"]
        or "sci_m_present_time" in ds.attrs["history"]
    )
    lone = tmp_path / "seg.tbd"
    lone.write_bytes((zoo / "slocum/maria-997-2022-165-0-10.tbd").read_bytes())
    with pytest.raises(FileFormatError, match="no .cac sensor-list cache"):
        ctdkit.read(lone)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.exceptions.MissingLatitudeWarning)
        ds = ctdkit.read(lone, cache=zoo / "slocum" / "cac")
    assert ds.sizes["sample"] == 332
    # each yo a leg: five dives and five climbs to 157 m in this segment
    assert ds["leg_direction"].values.tolist() == ["down", "up"] * 5


# ----------------------------------------------------------------------------- peers


def _peer_ctd(path):
    import ctd

    df = ctd.from_cnv(path)
    return {c: df[c].to_numpy(dtype=float) for c in df.columns} | {
        "_index": df.index.to_numpy(dtype=float)
    }


def _peer_sbs(path):
    from seabirdscientific.instrument_data import read_cnv_file

    ds = read_cnv_file(path, software="seasoft")
    return {str(k): np.asarray(v.values, dtype=float) for k, v in ds.data_vars.items()}


def _peer_pycnv(path):
    import contextlib
    import io
    import locale

    import pycnv

    saved = locale.setlocale(locale.LC_ALL)
    locale.setlocale(locale.LC_ALL, "C")  # pycnv fails under C.UTF-8 (peer_reads.tsv)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            c = pycnv.pycnv(str(path), verbosity=0)
    finally:
        locale.setlocale(locale.LC_ALL, saved)
    return {str(k): np.asarray(v, dtype=float) for k, v in c.data.items()}


PEERS = {"python-ctd": _peer_ctd, "seabirdscientific": _peer_sbs, "pycnv": _peer_pycnv}

#: Files each peer reads wrongly, and how (pinned: a fix upstream makes the test fail).
PEER_BUGS = {
    # whitespace-only data lines become NaN rows (4576 rows for 4442 data lines)
    ("python-ctd", "cnv/oceissues644_04dk_SBE19.cnv"): "rows",
    # silently return no rows
    ("pycnv", "cnv/odp_nafc_cab041_2023_012.pcnv"): "rows",
    ("pycnv", "cnv/oceissues2328_fathom_SBE19plus.cnv"): "rows",
    ("pycnv", "other/ecofoci_CTD001.ros"): "rows",
}


def _peer_reads(name, fn, path, n):
    """The peer's columns, or None when it fails or returns another number of rows."""
    logging.disable(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cols = fn(path)
    except Exception:  # noqa: BLE001 - a peer's failure is the result
        return None
    finally:
        logging.disable(logging.NOTSET)
    rows = len(next(iter(cols.values()))) if cols else 0
    return cols if rows == n else ("rows", rows)


@pytest.mark.parametrize("peer", list(PEERS))
def test_zoo_values_agree_with_each_peer_where_it_reads(zoo, peer):
    pytest.importorskip(
        {"python-ctd": "ctd", "seabirdscientific": "seabirdscientific"}.get(peer, peer)
    )
    fn = PEERS[peer]
    agreed = 0
    for rel, (n, *_) in {**READ, **SERIES}.items():
        if not rel.endswith((".cnv", ".pcnv", ".ros")):
            continue
        if peer == "python-ctd" and not (zoo / rel).read_bytes().isascii():
            continue  # python-ctd guesses the encoding of latin-1 files in ~1 s each (bench_io)
        cols = _peer_reads(peer, fn, zoo / rel, n)
        bug = PEER_BUGS.get((peer, rel))
        if bug == "rows":
            assert cols is None or isinstance(cols, tuple), f"{peer} now reads {rel}: unpin"
            continue
        if cols is None or isinstance(cols, tuple):
            continue  # the peer refuses the file (ctdkit reads it: test_zoo_reads)
        ds = _read(zoo / rel, rel)
        for var in ("temperature", "pressure", "depth", "timeJ", "timeS"):
            if var not in ds or "sbe_name" not in ds[var].attrs:
                continue
            theirs = cols.get(ds[var].attrs["sbe_name"])
            if theirs is None and var == "pressure" and "_index" in cols:
                theirs = cols["_index"]  # python-ctd's index is the pressure
            if theirs is None:
                continue
            if "IPTS-68" in ds[var].attrs.get("comment", ""):
                theirs = theirs * T68  # peers keep IPTS-68 as written
            ours = ds[var].values
            bad = ~np.isfinite(ours)  # ctdkit's NaN: the file's bad_flag (peers keep it)
            np.testing.assert_allclose(
                ours[~bad], theirs[~bad], rtol=1e-12, err_msg=f"{peer} {rel} {var}"
            )
        agreed += 1
    expected = {"python-ctd": 17, "seabirdscientific": 14, "pycnv": 29}[peer]  # + the SBE 56
    assert agreed == expected
