"""QC and gradients on real casts from ../shared/data (figures from its MANIFEST.md)."""

from __future__ import annotations

import numpy as np
import pytest

import ctdkit
from ctdkit.exceptions import ThresholdWarning


@pytest.fixture(scope="module")
def sigma(shared_data):
    return ctdkit.read(shared_data / "ctd" / "CTD_with_sigma_e00.cnv")


@pytest.fixture(scope="module")
def pirata(shared_data):
    return ctdkit.read(shared_data / "ctd" / "dPIRX010.cnv")


@pytest.fixture(scope="module")
def spiked(shared_data):
    return ctdkit.read(shared_data / "ctd" / "CTD-spiked-unfiltered.cnv.bz2")


def kept(ds, variable="temperature"):
    s = ctdkit.qc_summary(ds, variable)
    return 1 - s["n_flagged"] / s["n_samples"]


@pytest.mark.parametrize("variable", ["temperature", "temperature_2"])
def test_clean_binned_cast_keeps_99_percent(sigma, variable):
    # 1-dbar bins: the depth step is 1 m, so the thesis's per-step jump tests (tuned to its
    # 0.15 m sampling) are switched off; the spacing-independent 2 °C/m test remains.
    assert kept(ctdkit.despike(sigma, variable, max_dt=None, max_dz=None), variable) >= 0.99
    assert kept(ctdkit.wild_edit(sigma, variable), variable) >= 0.99
    assert kept(ctdkit.median_mad(sigma, variable), variable) >= 0.97


def test_median_mad_finds_the_manifest_spikes(sigma):
    # MANIFEST: CTD_with_sigma_e00.cnv has "4 tiny (≤0.08 °C)" spikes by the 7-point median rule
    out = ctdkit.median_mad(sigma)
    assert ctdkit.qc_summary(out)["flags"]["median_mad"] == 4


def test_thesis_defaults_on_one_metre_bins_reject_almost_everything(sigma):
    # documented limitation: 0.5 m depth jumps are exceeded by every 1 m bin, and ctdkit says so
    with (
        pytest.warns(ThresholdWarning, match=r"median depth step 0.99\d* m exceeds max_dz=0.5 m"),
        pytest.warns(ThresholdWarning, match="the 2 °C/m rule flags the thermocline"),
    ):
        s = ctdkit.qc_summary(ctdkit.despike(sigma))
    assert s["flags"]["depth_jump"] == s["n_samples"] - 1


def test_secondary_sensor_clean_primary_failure_flagged(pirata):
    # MANIFEST: T1 fails below ~967 dbar (32 bins), T2 is clean
    two = ctdkit.despike(pirata, "temperature_2", max_dt=None, max_dz=None)
    assert kept(two, "temperature_2") == 1.0
    one = ctdkit.despike(pirata, "temperature", max_dt=None, max_dz=None)
    bad = one["qc_flag"].values != 0
    assert 14 <= bad.sum() <= 32
    assert one["pressure"].values[bad].min() > 940


def test_gradient_maxima_match_manifest(sigma, pirata):
    # MANIFEST (1 m bins): −0.63 °C/m at 42 m; T2 of dPIRX010: −1.08 °C/m at 70 m
    # (bins there are on pressure; ctdkit uses TEOS-10 depth, ~1 % shallower)
    g = ctdkit.vertical_gradient(sigma, "bin", spacing=1.0)
    assert float(g["max_gradient"]) == pytest.approx(0.63, abs=0.01)
    assert float(g["z_max_gradient"]) == pytest.approx(42, abs=1.0)
    g2 = ctdkit.vertical_gradient(pirata, "bin", spacing=1.0, variable="temperature_2")
    assert float(g2["max_gradient"]) == pytest.approx(1.08, abs=0.01)
    assert float(g2["z_max_gradient"]) == pytest.approx(70, abs=1.0)


def test_raw_cast_wild_edit_and_down_leg_gradient(spiked):
    # raw 24 Hz cast, down and up: temperature itself is clean (MANIFEST)
    out = ctdkit.wild_edit(spiked)
    assert kept(out) >= 0.99
    g = ctdkit.vertical_gradient(out, "bin", spacing=1.0)  # leg='auto': the down-leg
    assert "prepared down leg" in g.attrs["history"]
    # MANIFEST: −0.74 °C/m at 60 m with bin-centre spacing on pressure; ctdkit divides by the
    # distance between the bins' mean depths, which are further apart in this heaving descent
    assert 0.55 < float(g["max_gradient"]) < 0.75
    assert float(g["z_max_gradient"]) == pytest.approx(60, abs=1.5)
    assert np.isfinite(g["gradient"].values).sum() > 900
