"""ctdkit.plot.ts_diagram and plot_section: what they draw, on real data."""

from __future__ import annotations

import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest

import ctdkit
import ctdkit.plot as cplot
from ctdkit import lake


def test_ts_diagram_on_argo(shared_data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(shared_data / "argo" / "D4903224_012.nc")
    ax = cplot.ts_diagram(ds)
    assert "S$_A$" in ax.get_xlabel() and "Θ" in ax.get_ylabel()
    pts = ax.collections[-1].get_offsets()
    assert len(pts) == np.isfinite(ds["salinity"].values).sum()
    # the sigma0 contours span the data's density range
    sig = ctdkit.derive(ds)["sigma0"].values
    labels = [float(t.get_text()) for t in ax.texts]
    assert min(labels) <= np.nanmin(sig) + 1 and max(labels) >= np.nanmax(sig) - 1
    plt.close(ax.figure)


def test_section_draws_thermocline_and_metalimnion(shared_data):
    ds = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    ax = cplot.plot_section(ds)
    assert len(ax.lines) == 3
    th = lake.thermocline_depth(ds["depth"].values, ds["temperature"].values)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), th)
    lo, hi = ax.get_ylim()
    assert lo == 18.0 and hi == 0.0  # depth downward
    plt.close(ax.figure)


def test_section_needs_binned_data():
    ds = ctdkit.make_profile(depth=[0.0, 1.0, 2.0], temperature=[10.0, 9.0, 8.0])
    with pytest.raises(ValueError, match="'depth' dimension"):
        cplot.plot_section(ds)


def test_ts_diagram_keeps_wild_samples_off_the_axes(shared_data):
    # dPIRX010's raw bottom samples read 100 °C / 100 g/kg: robust axes say how many are off
    ds = ctdkit.read(shared_data / "ctd" / "dPIRX010.cnv")
    ax = cplot.ts_diagram(ds)
    notes = [t.get_text() for t in ax.texts if "outside" in t.get_text()]
    assert len(notes) == 1 and 10 < int(notes[0].split()[0]) < 60
    lo, hi = ax.get_ylim()
    assert lo > -5 and hi < 35  # the tropical Atlantic water column, not the spikes
    plt.close(ax.figure)
    ax = cplot.ts_diagram(ds, robust=False)
    assert not [t for t in ax.texts if "outside" in t.get_text()]
    plt.close(ax.figure)


def test_section_of_a_missing_variable_names_the_file(shared_data):
    path = shared_data / "lake" / "Sparkling.daily.wtr"
    ds = ctdkit.read_wtr(path)
    with pytest.raises(ctdkit.exceptions.ProfileSchemaError, match=rf"^{path}: .*'nosuch'"):
        cplot.plot_section(ds, variable="nosuch")  # was a bare KeyError
    plt.close("all")
