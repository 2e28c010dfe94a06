"""write_netcdf output passes compliance-checker's CF-1.8 test and reads back identical."""

from __future__ import annotations

import shutil
import subprocess
import warnings

import pytest

import ctdkit
from ctdkit.io import read_netcdf, write_netcdf

FILES = [
    "zoo/cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv",  # 30 channels, Sea-Bird units
    "zoo/cnv/gapctd_SBE19plus_01908106_2023_06_19_0001.cnv",  # 4 Hz time axis (ns round trip)
    "zoo/btl/ecofoci_ctd001.btl",  # bottle file: names without long names
    "zoo/castaway/hyo2_11E101663_20120821_122817.csv",
    "zoo/argo/argopydata_D6901929_001D.nc",
    "zoo/slocum/electa-2023-143-00-050.tbd",  # glider: legs, GPS track, record_qc
]


@pytest.mark.skipif(shutil.which("compliance-checker") is None, reason="compliance-checker")
@pytest.mark.parametrize("rel", FILES)
def test_write_netcdf_passes_cf_1_8_and_round_trips(shared_data, tmp_path, rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.exceptions.CtdkitWarning)
        ds = ctdkit.read(shared_data / rel)
    out = tmp_path / "cast.nc"
    write_netcdf(ds, out)
    assert read_netcdf(out).identical(ds)
    r = subprocess.run(
        ["compliance-checker", "--test", "cf:1.8", "--format", "text", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    report = r.stdout
    assert "Corrective Actions" in report or "All tests passed" in report, report[-2000:]
    errors = report.split("Errors", 1)[1].split("Warnings", 1)[0] if "Errors" in report else ""
    assert not errors.strip(), errors
    import netCDF4

    with netCDF4.Dataset(out) as nc:
        for key in ("title", "source", "history", "references", "Conventions"):
            assert str(nc.getncattr(key)).strip(), key
