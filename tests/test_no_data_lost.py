"""No data lost: read → QC → write netCDF → read gives back every sample, flag and attribute;
QC only adds flags; one failed cast of a batch leaves the others intact and says why."""

from __future__ import annotations

import re

import numpy as np
import pytest
import xarray as xr

import ctdkit

REAL = [
    "ctd/ctd.cnv.gz",
    "ctd/BED0302.CNV",  # first scan is garbage (MANIFEST)
    "ctd/SBE19plus.cnv",  # loops and surface soak
    "ctd/dPIRX010.cnv",  # failing primary sensor
    "ctd/CTD_with_sigma_e00.cnv",  # non-ASCII channel name
    "ctd/d200321-001.ctd.gz",  # KEY = value header + CSV
    "argo/D4902337_219.nc",  # two profiles, QC flags
    "argo/D1901584_124.nc",  # every TEMP QC is 4
    "glider/voto_nrt.nc",  # NaN depths on deck
    "xbt/XBT.EDF",
]

pytestmark = pytest.mark.filterwarnings("ignore::ctdkit.exceptions.CtdkitWarning")


def _assert_kept(old: dict, new: dict, where: str) -> None:
    """Every attribute of ``old`` is in ``new`` with the same value (arrays compared by value)."""
    for key, value in old.items():
        assert key in new, f"{where}: attribute {key!r} lost"
        assert np.array_equal(np.asarray(new[key]), np.asarray(value)), f"{where}: {key!r} changed"


def _qc_all(ds: xr.Dataset) -> xr.Dataset:
    out = ctdkit.despike(ds, max_dz=None)
    out = ctdkit.wild_edit(out)
    return ctdkit.median_mad(out)


@pytest.mark.parametrize("rel", REAL)
def test_read_qc_write_read_loses_nothing(shared_data, tmp_path, rel):
    raw = ctdkit.read(shared_data / rel)
    flagged = _qc_all(raw)
    # QC only adds flags: every raw variable, value and attribute is still there, unchanged
    added = set(flagged.variables) - set(raw.variables)
    assert added | ({"qc_flag"} & set(raw.variables)) == {"qc_flag"}, added
    for name, var in raw.variables.items():
        assert flagged[name].dims == var.dims
        if name == "qc_flag":  # flags set by the reader (XBT wire break) are kept
            assert ((flagged[name].values & var.values) == var.values).all()
            continue
        assert flagged.variables[name].equals(var), name
        _assert_kept(var.attrs, flagged[name].attrs, name)
    _assert_kept({k: v for k, v in raw.attrs.items() if k != "history"}, flagged.attrs, "attrs")
    assert flagged.attrs["history"].startswith(raw.attrs["history"])
    # every sample has a flag, and the flags are independent of the file round trip
    assert flagged["qc_flag"].shape == raw["temperature"].shape
    path = tmp_path / "flagged.nc"
    ctdkit.write_netcdf(flagged, path)
    back = ctdkit.read(path)
    xr.testing.assert_identical(back, flagged)
    for name in back.variables:  # numbers keep their dtype (strings may come back as <U)
        a, b = back[name].dtype, flagged[name].dtype
        assert a == b or {a.kind, b.kind} <= set("OUS"), (name, a, b)
    assert ctdkit.qc_summary(back) == ctdkit.qc_summary(flagged)


def test_clean_masks_but_never_drops(shared_data):
    raw = ctdkit.read(shared_data / "ctd" / "BED0302.CNV")
    flagged = ctdkit.despike(raw)
    cleaned = ctdkit.clean(flagged)
    assert cleaned.sizes == raw.sizes
    bad = flagged["qc_flag"].values != 0
    assert np.isnan(cleaned["temperature"].values[bad]).all()
    np.testing.assert_array_equal(cleaned["temperature"].values[~bad], raw["temperature"][~bad])
    for name in raw.variables:
        if name != "temperature":
            assert cleaned[name].equals(raw[name]), name


def test_split_and_select_legs_keep_every_sample(shared_data):
    raw = ctdkit.read(shared_data / "ctd" / "SBE19plus.cnv")
    labelled = ctdkit.split_legs(raw)
    assert labelled.sizes["sample"] == raw.sizes["sample"]
    legs = [ctdkit.select_leg(labelled, k) for k in range(labelled.sizes["legs"])]
    unused = int((labelled["leg"].values == -1).sum())
    assert sum(leg.sizes["sample"] for leg in legs) + unused == raw.sizes["sample"]


def test_one_failed_fit_in_a_batch_leaves_the_others_intact():
    z = np.linspace(0.0, 50.0, 101)
    good = 20.0 - 10.0 / (1.0 + np.exp(-(z - 20.0) / 2.0))
    other = 18.0 - 8.0 / (1.0 + np.exp(-(z - 30.0) / 3.0))
    spoiled = [
        np.full(z.size, np.nan),  # no data
        np.full(z.size, 12.0),  # no thermocline
        np.where(z < 3.0, good, np.nan),  # too short
    ]
    casts = np.stack([good, *spoiled, other])
    batch = ctdkit.fit_thermocline(z, casts, model="tanh")
    alone = [ctdkit.fit_thermocline(z, t, model="tanh") for t in (good, other)]
    assert batch.success.tolist() == [True, False, False, False, True]
    for i, single in zip((0, 4), alone, strict=True):
        for key, value in single.params.items():
            assert batch.params[key][i] == pytest.approx(value, rel=1e-9, nan_ok=True), key
    msgs = batch.message.tolist()
    assert msgs[1].startswith("too few points")
    assert msgs[2].startswith("no thermocline")
    assert msgs[3].startswith("too few points")
    for i in (1, 2, 3):
        assert np.isnan(batch.params["z_max_gradient"][i])


def test_one_failed_fit_in_a_dataset_stack_is_reported_by_cast(shared_data):
    z = np.arange(0.0, 40.0, 0.5)
    t = 20.0 - 10.0 / (1.0 + np.exp(-(z - 15.0) / 2.0))
    casts = [
        ctdkit.make_profile(depth=z, temperature=t, latitude=45.0),
        ctdkit.make_profile(depth=z, temperature=np.full(z.size, 4.0), latitude=45.0),
    ]
    fit = ctdkit.fit_thermocline(ctdkit.stack_casts(casts), model="tanh")
    assert fit.success.tolist() == [True, False]
    assert fit.params["z_max_gradient"][0] == pytest.approx(15.0, abs=0.3)  # 0.5 m bins
    assert "no thermocline" in fit.message[1]
    with pytest.raises(ctdkit.CtdkitError, match="no thermocline"):
        ctdkit.fit_thermocline(ctdkit.stack_casts(casts), model="tanh", errors="raise")


def test_failed_overwrite_keeps_every_sample_of_the_old_file(shared_data, tmp_path, monkeypatch):
    """Issue #19: a write that fails half-way leaves the old file whole (atomic rename)."""
    path = tmp_path / "cast.nc"
    raw = ctdkit.read(shared_data / "ctd" / "SBE19plus.cnv")
    ctdkit.write_netcdf(raw, path)

    def half(self, target, *args, **kwargs):
        with open(target, "wb") as f:  # a netCDF cut off half-way, then the disk fills up
            f.write(path.read_bytes()[:1000])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", half)
    with pytest.raises(ctdkit.exceptions.WriteError, match="disk full.*the old file is kept"):
        ctdkit.write_netcdf(_qc_all(raw), path, overwrite=True)
    monkeypatch.undo()
    xr.testing.assert_identical(ctdkit.read(path), raw)
    assert [p.name for p in tmp_path.iterdir()] == ["cast.nc"]


def test_cli_convert_round_trip_loses_nothing(shared_data, tmp_path):
    from ctdkit.cli import main

    for rel in ("ctd/ctd.cnv.gz", "argo/D4902337_219.nc"):
        out = tmp_path / (rel.replace("/", "_") + ".nc")
        assert main(["convert", str(shared_data / rel), str(out)]) == 0
        back, ds = ctdkit.read(out), ctdkit.read(shared_data / rel)
        stamp = r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"  # the time of each read differs
        assert re.sub(stamp, "", back.attrs.pop("history")) == re.sub(
            stamp, "", ds.attrs.pop("history")
        )
        xr.testing.assert_identical(back, ds)
