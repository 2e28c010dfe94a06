"""``ctdkit lake`` and ``ctdkit derive`` end to end, and the ``ds.ctd`` methods of issue #17."""

from __future__ import annotations

import csv
import io
import json
import math
import warnings

import numpy as np
import pandas as pd
import pytest

import ctdkit
from ctdkit import lake


def test_lake_csv_matches_rlakeanalyzer(run_cli, shared_data):
    wtr = shared_data / "lake" / "Sparkling.daily.wtr"
    bth = shared_data / "lake" / "Sparkling.bth"
    res = run_cli("lake", wtr, "--bathymetry", bth, "--csv")
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader(io.StringIO(res.stdout)))
    ref = pd.read_csv(shared_data / "lake" / "reference" / "Sparkling.daily_rLakeAnalyzer.csv")
    assert list(rows[0]) == [
        "time",
        "thermocline_depth",
        "metalimnion_top",
        "metalimnion_bottom",
        "schmidt_stability",
        "center_buoyancy",
    ]
    assert len(rows) == len(ref) == 200
    for key, col in [
        ("thermocline_depth", "thermo_depth"),
        ("metalimnion_top", "meta_top"),
        ("metalimnion_bottom", "meta_bottom"),
        ("schmidt_stability", "schmidt_stability"),
        ("center_buoyancy", "center_buoyancy"),
    ]:
        ours = np.array([float(r[key]) for r in rows])
        np.testing.assert_array_equal(np.isnan(ours), np.isnan(ref[col].values))
        ok = ~np.isnan(ours)
        # the CSV carries full float precision: what the API gives (test_lake.py), 1e-8 / 1e-9 m
        np.testing.assert_allclose(ours[ok], ref[col].values[ok], rtol=1e-8, atol=1e-9)
    assert rows[0]["time"].startswith("2009-05-02T10:00")


def test_lake_json_gives_null_where_mixed(run_cli, shared_data):
    res = run_cli("lake", shared_data / "lake" / "Sparkling.daily.wtr", "--json")
    assert res.returncode == 0, res.stderr
    table = json.loads(res.stdout)
    nulls = [r for r in table if r["thermocline_depth"] is None]
    assert len(nulls) == 16 and all(r["metalimnion_top"] is None for r in nulls)
    assert "schmidt_stability" not in table[0]  # no bathymetry given


def test_lake_needs_an_output_format(run_cli, shared_data):
    res = run_cli("lake", shared_data / "lake" / "Sparkling.daily.wtr")
    assert res.returncode == 2 and "--json" in res.stderr


def test_derive_writes_cf_netcdf(run_cli, shared_data, tmp_path):
    out = tmp_path / "d.nc"
    res = run_cli("derive", shared_data / "ctd" / "dPIRX010.cnv", out)
    assert res.returncode == 0, res.stderr
    ds = ctdkit.read(out)
    assert ds["sigma0"].attrs["units"] == "kg m-3"
    assert "derive: TEOS-10" in ds.attrs["history"]
    assert 20 < float(ds["sigma0"].median()) < 28


def test_derive_without_position_fails_clearly(run_cli, shared_data, tmp_path):
    res = run_cli("derive", shared_data / "ctd" / "SBE19plus.cnv", tmp_path / "x.nc")
    assert res.returncode == 1
    assert "latitude" in res.stderr and "--latitude" in res.stderr
    assert not (tmp_path / "x.nc").exists()


def test_accessor_methods(shared_data):
    ds = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    bth = lake.read_bth(shared_data / "lake" / "Sparkling.bth")
    dens = ds.ctd.thermocline_depth(method="density")
    np.testing.assert_allclose(
        dens.values, lake.thermocline_depth(ds["depth"].values, ds["temperature"].values)
    )
    grad = ds.ctd.thermocline_depth()
    np.testing.assert_allclose(
        grad.values, ctdkit.thermocline_depth(ds["depth"].values, ds["temperature"].values)[0]
    )
    assert ds.ctd.schmidt_stability(bth).attrs["units"] == "J m-2"
    assert set(ds.ctd.metalimnion_depths().data_vars) == {"metalimnion_top", "metalimnion_bottom"}
    assert ds.ctd.center_buoyancy().sizes["cast"] == 200
    assert "sigma0" in ds.ctd.derive(freshwater=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        argo = ctdkit.read(shared_data / "argo" / "D4903224_012.nc")
    mld = argo.ctd.mixed_layer_depth("density")
    assert mld.sizes["cast"] == 2 and np.all(np.isfinite(mld.values))
    with pytest.raises(ValueError, match="method"):
        ds.ctd.thermocline_depth(method="spline")
    binned = ctdkit.read(shared_data / "ctd" / "dPIRX010.cnv").ctd.select_leg().ctd.bin_average(2.0)
    assert "depth" in binned.dims
    assert math.isfinite(float(binned.ctd.thermocline_depth(method="density")))


def _cli(capsys, *args):
    """(status, stdout, stderr) of ``ctdkit ARGS`` in process; a usage error gives 2."""
    from ctdkit.cli import main

    try:
        status = main([str(a) for a in args])
    except SystemExit as exc:
        status = exc.code
    out = capsys.readouterr()
    return status, out.out, out.err


def test_derive_and_lake_options_are_usage_errors(capsys, shared_data, tmp_path):
    """#19 on the #17 commands: NaN/out-of-range options exit 2 at parse time."""
    wtr = shared_data / "lake" / "Sparkling.daily.wtr"
    argo = shared_data / "argo" / "D4901079_007.nc"
    cases = [
        (["lake", wtr, "--json", "--mixed-cutoff", "nan"], "--mixed-cutoff"),
        (["lake", wtr, "--json", "--mixed-cutoff=-1"], "--mixed-cutoff"),
        (["derive", argo, tmp_path / "a.nc", "--longitude", "nan"], "--longitude"),
        (["derive", argo, tmp_path / "a.nc", "--longitude=400"], "--longitude"),
    ]
    for argv, name in cases:
        status, stdout, err = _cli(capsys, *argv)
        assert status == 2 and stdout == "", argv
        assert name in err.strip().splitlines()[-1], err
    assert not (tmp_path / "a.nc").exists()


@pytest.mark.filterwarnings("ignore::ctdkit.exceptions.CtdkitWarning")
def test_derive_refuses_an_existing_output_unless_overwrite(capsys, shared_data, tmp_path):
    argo = shared_data / "argo" / "D4901079_007.nc"
    out = tmp_path / "d.nc"
    out.write_bytes(b"precious")
    status, _, err = _cli(capsys, "derive", argo, out)
    assert status == 1 and "exists; pass --overwrite" in err and len(err.strip().splitlines()) == 1
    assert out.read_bytes() == b"precious"
    status, _, err = _cli(capsys, "derive", argo, out, "--overwrite")
    assert status == 0, err
    assert "sigma0" in ctdkit.read(out)


def test_bathymetry_errors_name_the_file(capsys, shared_data, tmp_path):
    wtr = shared_data / "lake" / "Sparkling.daily.wtr"
    missing = tmp_path / "nosuch.bth"
    status, _, err = _cli(capsys, "lake", wtr, "--csv", "--bathymetry", missing)
    assert status == 1 and err.strip() == f"ctdkit lake: error: {missing}: no such file"
    with pytest.raises(IsADirectoryError, match="expected a bathymetry"):
        lake.read_bth(tmp_path)
    swapped = tmp_path / "swapped.bth"
    swapped.write_text("Bathymetry Depths,Bathymetry Areas\n0,100\n3,20\n5,50\n")
    with pytest.warns(ctdkit.exceptions.ImplausibleValueWarning, match="grows with depth at 3–5 m"):
        lake.read_bth(swapped)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lake.read_bth(shared_data / "lake" / "Sparkling.bth")  # the real one shrinks with depth


@pytest.mark.filterwarnings("ignore::ctdkit.exceptions.CtdkitWarning")
def test_lake_row_of_a_single_cast_has_its_start_time(capsys, shared_data):
    """A .cnv cast has no time variable: the row's time is the header's start time, not null."""
    status, stdout, err = _cli(
        capsys, "lake", shared_data / "ctd" / "CTD_with_sigma_e00.cnv", "--json"
    )
    assert status == 0, err
    (row,) = json.loads(stdout)
    assert (
        row["time"] == "2013-07-12T12:59:29"
    )  # '# start_time = Jul 12 2013 12:59:29 [NMEA time, ...]'
    assert "median salinity 33" in err  # and the sea-water warning
