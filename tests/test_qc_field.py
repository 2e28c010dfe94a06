"""Field-standard QC: QARTOD (ioos_qc), Argo real-time tests, chains along time.

Each test on a synthetic case with a known answer, then on real data: the casts of
``TUNING_CLEAN`` were used to choose the default limits; ``HELD_BACK_CLEAN`` were chosen
before tuning and only run at the end (both must flag < 2 % of their samples in water).
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit.cli import main
from ctdkit.exceptions import ThresholdWarning
from ctdkit.qc import rules

#: Clean casts (MANIFEST) the limits were tuned on: (path under shared/data, variable).
TUNING_CLEAN = (
    ("ctd/CTD_with_sigma_e00.cnv", "temperature"),
    ("ctd/ctd.cnv.gz", "temperature"),
    ("ctd/d201211_0011.cnv.gz", "temperature"),
    ("ctd/sta0860.cnv", "temperature"),
    ("ctd/d200321-001.ctd.gz", "temperature"),
    ("ctd/SBE19plus.cnv", "temperature"),
    ("ctd/missing_whitespace.cnv", "temperature"),
    ("ctd/CTD-spiked-unfiltered.cnv.bz2", "temperature"),
    ("ctd/BED0302.CNV", "temperature"),
    ("ctd/small.cnv.bz2", "temperature"),
)
#: Clean casts held back (never run while tuning).
HELD_BACK_CLEAN = (
    ("ctd/dPIRX010.cnv", "temperature_2"),
    ("zoo/cnv/mcappola_LMG1701_004.cnv", "temperature"),
    ("zoo/cnv/smhi_SBE09_1387_20200414_1152_77_10_0336.cnv", "temperature"),
    ("zoo/cnv/ecofoci_ctd001.cnv", "temperature"),
    ("zoo/cnv/odp_hakai_8_binAvg_SBE19plus_01907674_2024_04_11_0009.cnv", "temperature"),
    ("zoo/cnv/hyo2_SBE_9_Block026WTransect1_Pisces.cnv", "temperature"),
    ("zoo/cnv/sbs_19plus_V2_CTD-processing_example.cnv", "temperature"),
)


def cli_json(capsys, *args):
    status = main([str(a) for a in args])
    out = capsys.readouterr()
    assert status == 0, out.err
    return json.loads(out.out)


def lake_cast(step=0.5):
    """A binned lake cast: 22 °C epilimnion, a 2.9 °C/m thermocline at 6–9 m, 7 °C below."""
    z = np.arange(0.0, 30.0 + step / 2, step)
    t = np.interp(z, [0, 5.5, 6.0, 9.0, 9.5, 30], [22.0, 21.9, 21.5, 12.8, 12.0, 7.0])
    return ctdkit.make_profile(depth=z, temperature=t)


# --- QARTOD -----------------------------------------------------------------------------------
def test_qartod_tests_on_synthetic_cases():
    ds = lake_cast()
    t = ds["temperature"].values
    t[[10, 40]] += [3.0, -1.5]  # a failing and a suspect spike
    t[50] = 45.0  # beyond the sensor's range
    out = ctdkit.qartod(ds)
    agg = out["temperature_qartod_flag"].values
    assert agg[10] == 4 and agg[40] == 3 and agg[50] == 4
    assert np.count_nonzero(agg >= 3) <= 5  # the spikes' neighbours at most, never the thermocline
    assert out["temperature_qartod_spike"].values[[0, -1]].tolist() == [2, 2]  # ends: not evaluated
    assert set(np.unique(out["temperature_qartod_rate_of_change"].values)) == {2}  # no time
    a = out["temperature_qartod_flag"].attrs
    assert a["flag_meanings"] == "pass not_evaluated suspect fail missing"
    assert a["flag_values"].tolist() == [1, 2, 3, 4, 9]
    assert "temperature_qartod_flag" in out["temperature"].attrs["ancillary_variables"]
    # honoured by every analysis
    assert np.isnan(ctdkit.qc.apply_flags(out)["temperature"].values[[10, 40, 50]]).all()


def test_qartod_thermocline_is_not_a_spike_but_the_thesis_rule_warns():
    ds = lake_cast()
    assert ctdkit.flag_report(ctdkit.qartod(ds))["n_flagged"] == 0
    with pytest.warns(ThresholdWarning) as record:
        out = ctdkit.despike(ds)
    assert any("the 2 °C/m rule flags the thermocline" in str(w.message) for w in record)
    assert any("see method='qartod'" in str(w.message) for w in record)
    assert ctdkit.qc_summary(out)["n_flagged"] > 0.2 * ds.sizes["sample"]
    quiet = ctdkit.despike(ds, max_dz=None, max_dtdz=None, max_dt=None)  # flags nothing: no warning
    assert ctdkit.qc_summary(quiet)["n_flagged"] == 0


def test_qartod_density_inversion_and_flat_line_with_time():
    z = np.arange(0.0, 100.0, 0.05)
    n = z.size
    t = 20.0 - 0.05 * z + 0.001 * np.sin(np.arange(n))
    s = 35.0 + 0.01 * z
    s[1000:1005] -= 0.3  # fresher water under saltier: an inversion of ≈0.23 kg/m³
    t[1500:1800] = t[1500]  # a sensor stuck for 300 scans = 12.5 s at 24 Hz
    ds = ctdkit.make_profile(depth=z, temperature=t)
    ds["salinity"] = ("sample", s)
    ds.attrs.update(interval=1 / 24, interval_unit="seconds")
    out = ctdkit.qartod(ds)
    inv = out["temperature_qartod_density_inversion"].values
    assert set(np.flatnonzero(inv >= 3)) <= set(range(998, 1007)) and inv[999] == 4
    flat = out["temperature_qartod_flat_line"].values
    assert (flat[1500 + 240 + 1 : 1800] == 3).all() and (flat[:1500] == 1).all()
    roc = out["temperature_qartod_rate_of_change"].values
    assert (roc == 1).mean() > 0.99


@settings(max_examples=20, deadline=None)
@given(
    extra=st.floats(0.1, 15.0),
    where=st.integers(1, 30),
    gradient=st.floats(0.0, 3.0),
)
def test_property_planted_spike_always_fails(extra, where, gradient):
    # a reversal larger than the 2 °C fail limit on both sides, whatever the thermocline
    z = np.arange(0.0, 8.0, 0.25)
    t = 25.0 - gradient * z
    t[where] += 2.0 + 0.25 * gradient + extra
    agg = ctdkit.qartod(ctdkit.make_profile(depth=z, temperature=t))["temperature_qartod_flag"]
    assert agg.values[where] == 4
    assert np.count_nonzero(agg.values >= 3) == 1


# --- Argo real-time tests ----------------------------------------------------------------------
def test_argo_tests_on_synthetic_profile():
    p = np.arange(0.0, 1000.0, 5.0)
    t = 25.0 * np.exp(-p / 300.0) + 3.0
    t[[20, 150]] += [10.0, 2.5]  # above the 6 °C limit at 100 dbar, the 2 °C limit at 750 dbar
    p2 = p.copy()
    p2[60] = p2[59]  # pressure not increasing
    ds = ctdkit.make_profile(depth=p2, temperature=t)
    ds["salinity"] = ("sample", np.full(p.size, 35.0))
    ds["salinity"].values[100] = 34.0  # lighter water below: density inversion
    out = ctdkit.argo_qc(ds)
    assert np.flatnonzero(out["temperature_argo_spike"].values == 4).tolist() == [20, 150]
    assert np.flatnonzero(out["temperature_argo_pressure_increasing"].values == 4).tolist() == [60]
    assert out["temperature_argo_density_inversion"].values[[99, 100]].tolist() == [4, 4]
    assert np.flatnonzero(out["temperature_argo_gradient"].values == 4).tolist() == [20]
    assert (out["temperature_argo_stuck_value"].values == 1).all()
    stuck = ctdkit.argo_qc(ds.assign(temperature=("sample", np.full(p.size, 4.0))))
    assert (stuck["temperature_argo_stuck_value"].values == 4).all()


def test_argo_own_flags_are_still_read(shared_data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read_netcdf(shared_data / "argo" / "D2902269_009.nc", qc="keep")
    kept = ctdkit.qc.apply_flags(ds)["temperature"]
    assert int(np.isfinite(kept.values).sum()) <= 98  # MANIFEST: only 98 levels have QC = 1
    out = ctdkit.argo_qc(ds)
    assert "temperature_argo_flag" in out and "temperature_qc" in out


# --- chains along time -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def chain(shared_data):
    return ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")


def test_chain_clean_and_corrupted_row(chain):
    clean = ctdkit.chain_qc(chain)
    report = ctdkit.flag_report(clean)
    assert report["n_flagged"] / report["n_samples"] < 0.01  # < 1 % of a clean chain
    assert report["flags"]["chain_whole_profile"] == 0 and report["flags"]["chain_spike"] == 0
    t = chain["temperature"].values.copy()
    rng = np.random.default_rng(3)
    t[100] = t[100] + rng.uniform(1.5, 4.0, t.shape[1]) * rng.choice([-1, 1], t.shape[1])
    bad = ctdkit.chain_qc(chain.assign(temperature=(chain["temperature"].dims, t)))
    flags = bad["temperature_chain_whole_profile"].values
    assert (flags[100] == 4).all() and np.count_nonzero(flags == 4) == t.shape[1]
    # the fit or gradient of that record now has nothing to work with
    masked = ctdkit.qc.apply_flags(bad)["temperature"].values
    assert np.isnan(masked[100]).all() and np.isfinite(masked[99]).all()


def test_chain_kernels_spike_and_flat_line():
    t = np.tile(np.linspace(20.0, 6.0, 5), (40, 1)) + np.linspace(0.0, 2.0, 40)[:, None]
    t[7, 2] += 5.0
    t[20:32, 4] = t[20, 4]
    assert np.flatnonzero(rules.chain_spike_array(t)[:, 2] == 4).tolist() == [7]
    flat = rules.chain_flat_line_array(t)[:, 4]
    assert (flat[20:32] == 4).all() and (flat[:20] == 1).all()
    with pytest.raises(Exception, match="chain_qc needs a chain"):
        ctdkit.chain_qc(ctdkit.make_profile(depth=[0.0, 1.0], temperature=[2.0, 1.0]))
    days = pd.date_range("2009-06-01", periods=40)
    ds = xr.Dataset(
        {"temperature": (("cast", "depth"), t), "time": ("cast", days[::-1])},
        coords={"depth": np.arange(5.0)},
    )  # records out of time order are tested in time order
    out = ctdkit.chain_qc(ds)
    assert out["temperature_chain_spike"].values[7, 2] == 4


# --- `ctdkit qc` defaults on planted and on real casts ----------------------------------------
def test_qc_cli_catches_every_planted_sample(capsys, tmp_path):
    import importlib.util
    import sys
    from pathlib import Path

    spec = importlib.util.spec_from_file_location("tp", Path(__file__).with_name("test_prepare.py"))
    tp = importlib.util.module_from_spec(spec)
    sys.modules["tp"] = tp
    spec.loader.exec_module(tp)
    ds, sp = tp.raw_cast()
    d0, _ = sp["down"]
    glitch, spikes = d0 + 300, [d0 + 600, d0 + 900, d0 + 1400]
    ds["depth"].values[glitch] = ds["pressure"].values[glitch] = -26730.0
    ds["temperature"].values[spikes] += [2.5, -3.0, 5.0]
    path = tmp_path / "planted.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the −26 730 m depth is implausible: that is the point
        ctdkit.write_netcdf(ds, path)
    info = cli_json(capsys, "qc", path, "--json", "--out", tmp_path / "flagged.nc")
    assert info["method"] == "qartod" and info["prepared"]
    assert info["flags"]["in_air"] == 48 and info["flags"]["pressure_glitch"] == 1
    assert info["flags"]["qartod_spike"] >= 3
    back = ctdkit.read_netcdf(tmp_path / "flagged.nc")
    agg = back["temperature_qartod_flag"].values
    assert (agg[spikes] == 4).all()
    air = slice(*sp["air"])
    assert (back["prepare_flag"].values[air] & 1).all() and back["prepare_flag"].values[glitch] & 2
    assert info["percent_flagged_in_water"] < 2.0


def _percent_flagged(capsys, path, variable):
    info = cli_json(capsys, "qc", path, "--variable", variable, "--json")
    return info["percent_flagged_in_water"]


@pytest.mark.parametrize(("name", "variable"), TUNING_CLEAN + HELD_BACK_CLEAN)
def test_qc_default_flags_under_two_percent_of_clean_casts(capsys, shared_data, name, variable):
    assert _percent_flagged(capsys, shared_data / name, variable) < 2.0


def test_qc_cli_on_chain_and_thesis_warning(capsys, shared_data):
    info = cli_json(capsys, "qc", shared_data / "lake" / "Sparkling.daily.wtr", "--json")
    assert info["method"] == "chain" and info["n_flagged"] / info["n_samples"] < 0.01
    status = main(["qc", str(shared_data / "ctd" / "CTD_with_sigma_e00.cnv"), "--method", "thesis"])
    err = capsys.readouterr().err
    assert status == 0 and "the 2 °C/m rule flags the thermocline of this cast" in err
