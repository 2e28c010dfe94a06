"""QC kernels and the Dataset layer: thesis despike (§4.2.1), Wild Edit, median/MAD."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import ctdkit
from ctdkit.exceptions import ProfileSchemaError
from ctdkit.qc import kernels as qc


def synthetic_cast(n=2000, step=0.15, seed=0):
    """A thesis-like cast: 0.15 m per sample (1 m/s, 15 ms), thermocline, small noise."""
    rng = np.random.default_rng(seed)
    z = np.arange(n) * step
    t = 20.0 - 4.0 / (1 + np.exp(-(z - 150.0) / 3.0)) + rng.normal(0, 0.002, n)
    return z, t


def inject(z, t, seed=1, n_spikes=12):
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(np.arange(10, z.size - 10), n_spikes, replace=False))
    idx = idx[np.diff(np.r_[-10, idx]) > 3]  # isolated spikes
    t = t.copy()
    t[idx] += rng.choice([-1, 1], idx.size) * rng.uniform(1.0, 5.0, idx.size)
    return t, idx


# --- thesis rule -----------------------------------------------------------------------------


def test_despike_flags_injected_spikes_and_only_them():
    z, t = synthetic_cast()
    spiked, idx = inject(z, t)
    r = qc.despike_array(spiked, z)
    np.testing.assert_array_equal(np.flatnonzero(r.flags), idx)
    assert r.counts["temperature_jump"] == idx.size
    assert r.counts["gradient"] == idx.size  # a 1 °C jump over 0.15 m is > 2 °C/m too
    assert qc.despike_array(t, z).n_flagged == 0  # the clean cast keeps every sample


def test_despike_depth_jump_and_thresholds_are_parameters():
    z = np.arange(10) * 0.15
    z_bad = z.copy()
    z_bad[4] += 2.0  # a depth spike
    t = np.full(10, 15.0)
    r = qc.despike_array(t, z_bad)
    assert np.flatnonzero(r.flags).tolist() == [4]
    assert r.flags[4] == qc.FLAG_BITS["depth_jump"]
    assert qc.despike_array(t, z_bad, max_dz=3.0).n_flagged == 0
    assert qc.despike_array(t, z_bad, max_dz=None).n_flagged == 0
    tt = t.copy()
    tt[5] = 15.3  # 0.3 °C: fine at 0.5 °C, a jump at 0.2 °C; 2 °C/m over 0.15 m → gradient too
    assert qc.despike_array(tt, z).counts["temperature_jump"] == 0
    assert qc.despike_array(tt, z, max_dt=0.2, max_dtdz=None).flags[5] == 2


def test_despike_compares_with_previous_accepted_sample():
    # after a rejected sample the reference stays the last accepted one (thesis §4.2.1):
    # 20 → 20.4 (ok) → 20.8 (ok) but 20 → 25 (bad) → 20.4: 20.4 vs 20, ok
    z = np.arange(5) * 0.2
    t = np.array([20.0, 25.0, 20.4, 20.8, 21.6])
    r = qc.despike_array(t, z, max_dtdz=None)
    assert np.flatnonzero(r.flags).tolist() == [1, 4]  # 21.6 − 20.8 = 0.8 > 0.5
    # comparing with the previous *raw* sample would also have flagged sample 2 (20.4 − 25)


def test_despike_infinite_gradient_and_nan():
    z = np.array([0.0, 0.15, 0.15, 0.3, np.nan, 0.45])
    t = np.array([10.0, 10.01, 10.02, 10.02, 10.0, np.nan])
    r = qc.despike_array(t, z)
    assert r.flags.tolist() == [0, 0, 8, 0, 1, 1]  # same depth, different T: infinite gradient
    assert r.counts["missing"] == 2


def test_max_run_reanchors_after_a_garbage_first_sample():
    z, t = synthetic_cast(200)
    t = t.copy()
    t[0] = 99.0  # BED0302.CNV-style garbage first scan
    locked = qc.despike_array(t, z)
    assert locked.n_flagged == 199  # thesis rule: everything after it is rejected
    r = qc.despike_array(t, z, max_run=5)
    assert r.n_flagged == 5


@pytest.mark.skipif(not qc.numba_available(), reason="numba not installed")
def test_numba_equals_python_fallback():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.normal(0, 0.3, (4, 3000)), axis=-1)
    z = np.cumsum(rng.uniform(-0.2, 0.6, (4, 3000)), axis=-1)
    t[rng.random(t.shape) < 0.01] = np.nan
    for kw in ({}, {"max_run": 7}, {"max_dt": 0.2, "max_dz": None}):
        a = qc.despike_array(t, z, engine="numba", **kw)
        b = qc.despike_array(t, z, engine="python", **kw)
        np.testing.assert_array_equal(a.flags, b.flags)
        assert a.n_flagged > 0


def test_env_var_forces_python_engine():
    import os
    import subprocess
    import sys

    from tests.conftest import ROOT

    code = (
        "import ctdkit.qc.kernels as q, ctdkit.binning as b; "
        "print(q.numba_available(), b._bin_sums_numba)"
    )
    env = {**os.environ, "CTDKIT_DISABLE_NUMBA": "1", "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.stdout.split() == ["False", "None"], out.stderr


def test_engine_numba_without_numba_raises(monkeypatch):
    monkeypatch.setattr(qc, "_despike_rows_numba", None)
    with pytest.raises(ValueError, match="engine='numba' needs numba"):
        qc.despike_array([1.0, 2.0], [0.0, 0.1], engine="numba")
    assert qc.despike_array([1.0, 9.0], [0.0, 0.1]).n_flagged == 1  # 'auto' falls back


@pytest.mark.filterwarnings("ignore::ctdkit.exceptions.ThresholdWarning")
@settings(max_examples=40, deadline=None)
@given(
    t=arrays(np.float64, (3, 40), elements=st.floats(0, 3) | st.just(np.nan)),
    z=arrays(np.float64, (3, 40), elements=st.floats(0, 2)),
    max_run=st.none() | st.integers(1, 5),
)
def test_property_numba_equals_python(t, z, max_run):
    kw = {"max_run": max_run}
    a = qc.despike_array(t, np.cumsum(z, axis=-1), engine="auto", **kw).flags
    b = qc.despike_array(t, np.cumsum(z, axis=-1), engine="python", **kw).flags
    np.testing.assert_array_equal(a, b)


@pytest.mark.skipif(not qc.numba_available(), reason="numba not installed")
def test_binning_numba_sums_equal_numpy_bincount():
    from ctdkit import binning

    rng = np.random.default_rng(5)
    v = rng.normal(size=(3, 5000))
    v[rng.random(v.shape) < 0.05] = np.nan
    idx = rng.integers(-1, 40, v.shape)
    out = []
    for fn in (binning._bin_sums_numba, binning._bin_sums_numpy):
        total, count = np.zeros((3, 40)), np.zeros((3, 40), dtype=np.int64)
        fn(idx, v, total, count)
        out.append((total, count))
    np.testing.assert_array_equal(out[0][0], out[1][0])  # bit-identical: same summation order
    np.testing.assert_array_equal(out[0][1], out[1][1])
    z = np.r_[rng.uniform(-5, 45, 5000), [0.0, 40.0, 39.999999, np.nan, np.inf, -np.inf, 1e300]]
    e = binning.bin_edges(np.array([0.0, 39.0]), 0.5)
    via_numba = binning.bin_index(z, e)
    np.testing.assert_array_equal(via_numba, binning._bin_index_numpy(z, 0.0, 0.5, 39.5, 79))
    assert via_numba[-7:].tolist() == [0, -1, -1, -1, -1, -1, -1]


def test_many_casts_at_once_equal_one_by_one():
    z, t = synthetic_cast(500)
    casts = np.stack([inject(z, t, seed=s)[0] for s in range(3)])
    together = qc.despike_array(casts, z).flags
    for k in range(3):
        np.testing.assert_array_equal(together[k], qc.despike_array(casts[k], z).flags)


@pytest.mark.filterwarnings("ignore::ctdkit.exceptions.ThresholdWarning")
@settings(max_examples=60, deadline=None)
@given(
    t=arrays(np.float64, st.integers(1, 60), elements=st.floats(-2, 35) | st.just(np.nan)),
    dz=st.floats(0.01, 1.0),
)
def test_property_despike_never_adds_or_reorders_and_is_pure(t, dz):
    z = np.arange(t.size) * dz
    ds = ctdkit.make_profile(depth=z, temperature=t, validate=False)
    out = ctdkit.despike(ds)
    assert out.sizes["sample"] == t.size
    np.testing.assert_array_equal(out["temperature"].values, t)  # same samples, same order
    np.testing.assert_array_equal(out["depth"].values, z)
    again = ctdkit.despike(ds)
    np.testing.assert_array_equal(out["qc_flag"].values, again["qc_flag"].values)
    clean = ctdkit.clean(out)["temperature"].values
    assert np.isnan(clean[out["qc_flag"].values != 0]).all()
    np.testing.assert_array_equal(clean[out["qc_flag"].values == 0], t[out["qc_flag"].values == 0])


def test_despike_error_paths():
    with pytest.raises(ValueError, match="max_dt must be finite and > 0; found -1"):
        qc.despike_array([1.0, 2.0], [0.0, 1.0], max_dt=-1)
    with pytest.raises(ValueError, match="engine must be one of 'auto', 'numba', 'python'"):
        qc.despike_array([1.0, 2.0], [0.0, 1.0], engine="fast")
    with pytest.raises(ValueError, match=r"depth must broadcast .* \(3,\); found \(2,\)"):
        qc.despike_array([1.0, 2.0, 3.0], [0.0, 1.0])
    with pytest.raises(TypeError, match="temperature must be numeric"):
        qc.despike_array("abc", [0.0])


# --- Wild Edit and median/MAD ----------------------------------------------------------------


def test_wild_edit_flags_spikes_only():
    z, t = synthetic_cast(3000)
    spiked, idx = inject(z, t, n_spikes=8)
    r = qc.wild_edit_array(spiked, block=100)
    np.testing.assert_array_equal(np.flatnonzero(r.flags), idx)
    assert r.counts == {"missing": 0, "wild_edit": idx.size}


def test_wild_edit_keep_and_nan_and_partial_block():
    x = np.r_[np.zeros(150), np.nan]
    x[10] = 1e-3
    assert qc.wild_edit_array(x).flags.tolist().count(16) == 1
    r = qc.wild_edit_array(x, keep=0.01)
    assert r.counts == {"missing": 1, "wild_edit": 0}


def test_wild_edit_error_paths():
    with pytest.raises(ValueError, match="block must be an integer >= 2"):
        qc.wild_edit_array([1.0, 2.0], block=1)
    with pytest.raises(ValueError, match="n2 must be finite and > 0"):
        qc.wild_edit_array([1.0, 2.0], n2=0)


def test_median_mad_flags_spikes_only():
    z, t = synthetic_cast()
    spiked, idx = inject(z, t)
    r = qc.median_mad_array(spiked)
    np.testing.assert_array_equal(np.flatnonzero(r.flags), idx)
    assert qc.median_mad_array(t).n_flagged == 0


def test_median_mad_error_paths():
    with pytest.raises(ValueError, match="window must be an odd integer >= 3"):
        qc.median_mad_array([1.0, 2.0, 3.0], window=4)
    with pytest.raises(ValueError, match="n_mad must be finite"):
        qc.median_mad_array([1.0, 2.0, 3.0], n_mad=float("nan"))


# --- Dataset layer ---------------------------------------------------------------------------


def test_dataset_flags_cf_attrs_history_and_combination():
    z, t = synthetic_cast()
    spiked, idx = inject(z, t)
    ds = ctdkit.make_profile(depth=z, temperature=spiked)
    out = ctdkit.despike(ds)
    f = out["qc_flag"]
    assert f.dtype == np.uint8
    assert f.attrs["flag_meanings"].split() == list(qc.FLAG_BITS)
    np.testing.assert_array_equal(f.attrs["flag_masks"], [1, 2, 4, 8, 16, 32, 64])
    np.testing.assert_array_equal(f.attrs["flag_values"], f.attrs["flag_masks"])
    assert out["temperature"].attrs["ancillary_variables"] == "qc_flag"
    assert f"{idx.size} of {z.size} flagged" in out.attrs["history"]
    assert f"temperature_jump={idx.size}" in out.attrs["history"]
    both = ctdkit.median_mad(out)  # bits accumulate: two reasons on the same samples
    s = ctdkit.qc_summary(both)
    assert s["n_flagged"] == idx.size
    assert s["flags"]["median_mad"] == idx.size and s["flags"]["temperature_jump"] == idx.size
    only_wild = ctdkit.clean(both, reasons=["median_mad"])
    assert np.isnan(only_wild["temperature"].values).sum() == idx.size
    assert both.sizes == ds.sizes
    again = ctdkit.despike(both)  # re-running replaces its own bits only
    np.testing.assert_array_equal(again["qc_flag"].values, both["qc_flag"].values)


def test_dataset_stack_of_casts_and_secondary_sensor():
    z, t = synthetic_cast(400)
    a = ctdkit.make_profile(
        depth=z, temperature=inject(z, t, seed=1)[0], extra={"temperature_2": t}
    )
    b = ctdkit.make_profile(depth=z[:300], temperature=t[:300], extra={"temperature_2": t[:300]})
    stack = ctdkit.stack_casts([a, b])
    out = stack.ctd.despike()
    assert out["qc_flag"].dims == ("cast", "sample")
    np.testing.assert_array_equal(out["qc_flag"].values[0], ctdkit.despike(a)["qc_flag"].values)
    assert (out["qc_flag"].values[1, 300:] == 1).all()  # padding is 'missing'
    two = ctdkit.median_mad(stack, "temperature_2")
    assert "temperature_2_qc_flag" in two and "qc_flag" not in two


def test_binned_cast_and_accessor():
    ds = ctdkit.datasets.load("thesis-parabola")
    out = ds.ctd.despike()
    assert out["qc_flag"].dims == ("depth",)
    assert out.ctd.qc_summary()["n_flagged"] == 0
    assert isinstance(out.ctd.clean(), xr.Dataset)
    assert out.ctd.wild_edit().ctd.median_mad().ctd.qc_summary()["n_samples"] == ds.sizes["depth"]


def test_dataset_error_paths():
    ds = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[1.0, 2.0])
    with pytest.raises(ProfileSchemaError, match="no variable 'salinity'"):
        ctdkit.despike(ds, "salinity")
    with pytest.raises(ProfileSchemaError, match="no flag variable 'qc_flag'.*run ctdkit.despike"):
        ctdkit.clean(ds)
    with pytest.raises(ValueError, match="reason must be one of 'missing'"):
        ctdkit.clean(ctdkit.despike(ds), reasons=["spike"])
    with pytest.raises(TypeError, match="profile must be an xarray.Dataset"):
        ctdkit.despike(np.zeros(3))


# --- stuck values (a dead sensor, an XBT wire break) -----------------------------------------


def test_stuck_value_flags_the_trailing_run_and_its_lead_in():
    z = np.arange(0.0, 60.0, 0.5)
    t = 20.0 - 0.05 * z
    t[:30] = 21.23  # a well-mixed layer read at 0.01 °C: identical, but inside the record
    t[100] = 16.7  # the wire breaking ...
    t[101:] = -2.53  # ... and the value it reports to the end
    r = qc.stuck_value_array(t, z)
    assert np.flatnonzero(r.flags).tolist() == list(range(100, z.size))
    assert r.tests == ("missing", "stuck_value")
    # inside runs only with trailing=False; too short or too shallow runs never
    every = qc.stuck_value_array(t, z, trailing=False)
    assert set(range(30)) <= set(np.flatnonzero(every.flags))
    assert not qc.stuck_value_array(t, z, min_run=30).flags.any()
    assert not qc.stuck_value_array(t, z * 0.01).flags.any()  # 0.2 m is a stationary probe
    # rows are independent
    both = qc.stuck_value_array(np.stack([t, 20.0 - 0.05 * z]), z)
    assert not both.flags[1].any() and np.count_nonzero(both.flags[0]) == 20
    with pytest.raises(ValueError, match="min_run must be an integer >= 2"):
        qc.stuck_value_array(t, z, min_run=1)


def test_xbt_wire_break_is_flagged_on_read(shared_data):
    # MANIFEST: XBT.EDF wire break at 84.4 m, T pinned at -2.53 °C down to 460 m
    ds = ctdkit.read(shared_data / "xbt" / "XBT.EDF")
    bad = np.flatnonzero(ds["qc_flag"].values)
    assert ds["depth"].values[bad[0]] == pytest.approx(83.77)  # 16.7 °C, the break itself
    assert bad.tolist() == list(range(bad[0], ds.sizes["sample"]))
    assert ctdkit.qc_summary(ds)["flags"]["stuck_value"] == 600
    assert "stuck_value" in ds.attrs["history"]
    # the fit no longer sees a 21 °C "thermocline" at the break: the warm layer at 8-15 m
    fit = ctdkit.fit_thermocline(ds)
    assert fit.success and 12.0 < fit.params["z_max_gradient"] < 13.5
    # other readers add no flags
    assert "qc_flag" not in ctdkit.read(shared_data / "ctd" / "ctd.cnv.gz").variables
