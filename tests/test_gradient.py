"""Gradient kernels (eq. 4.1–4.5, fig. 4.7) and ctdkit.vertical_gradient."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit.gradient import kernels as gr


def _methods(z, t):
    return {
        "diff": gr.first_difference(z, t),
        "moving-average": gr.moving_average_gradient(z, t, 10),
        "bin": gr.bin_gradient(z, t, 1.6),
    }


def test_linear_profile_gives_constant_gradient_for_every_method():
    z = np.arange(0.0, 30.0, 0.15)
    t = 25.0 - 0.3 * z  # G = −dT/dz = +0.3 °C/m
    for name, r in _methods(z, t).items():
        np.testing.assert_allclose(r.gradient, 0.3, rtol=1e-10, err_msg=name)
        np.testing.assert_allclose(r.dtdz, -0.3, rtol=1e-10, err_msg=name)
        assert r.method == name


@settings(max_examples=80, deadline=None)
@given(
    a=st.floats(-5, 30),
    b=st.floats(-2, 2).filter(lambda x: abs(x) > 1e-3),
    step=st.floats(0.01, 0.7),
    spacing=st.floats(0.05, 8.0),
    n=st.integers(20, 300),
    window=st.integers(1, 15),
)
def test_property_gradient_of_linear_is_minus_b_for_any_spacing(a, b, step, spacing, n, window):
    rng = np.random.default_rng(n)
    z = np.cumsum(rng.uniform(0.2, 1.8, n) * step)  # irregular sampling
    t = a + b * z
    for r in (
        gr.first_difference(z, t),
        gr.moving_average_gradient(z, t, min(window, n - 1)),
        gr.bin_gradient(z, t, spacing),
    ):
        g = r.gradient[np.isfinite(r.gradient)]
        np.testing.assert_allclose(g, -b, rtol=1e-6, atol=1e-9 * (1 + abs(a) / step))


def test_first_difference_midpoints_sign_and_up_leg():
    r = gr.first_difference([0.0, 1.0, 3.0], [20.0, 19.0, 15.0])  # eq. 4.4
    np.testing.assert_array_equal(r.depth, [0.5, 2.0])
    np.testing.assert_array_equal(r.gradient, [1.0, 2.0])
    up = gr.first_difference([3.0, 1.0, 0.0], [15.0, 19.0, 20.0])  # same sign on an up-leg
    np.testing.assert_array_equal(up.gradient, [2.0, 1.0])
    assert r.max_gradient == 2.0 and r.z_max_gradient == 2.0


def test_first_difference_skips_nan_and_zero_step():
    z = [0.0, 1.0, np.nan, 2.0, 2.0, 3.0]
    t = [10.0, 9.0, 5.0, 8.0, 7.0, np.nan]
    r = gr.first_difference(z, t)
    np.testing.assert_array_equal(r.depth[:3], [0.5, 1.5, 2.0])
    np.testing.assert_array_equal(r.gradient[:3], [1.0, 1.0, np.nan])  # 2.0 → 2.0: NaN
    assert np.isnan(r.gradient[3:]).all()  # padding at the end


def test_moving_average_is_mean_of_first_differences():
    rng = np.random.default_rng(0)
    z = np.arange(0, 50, 0.15)
    t = 20 - 0.1 * z + rng.normal(0, 0.01, z.size)
    fd = gr.first_difference(z, t)
    for n in (10, 11, 40):
        r = gr.moving_average_gradient(z, t, n)
        assert r.gradient.size == fd.gradient.size - n + 1
        np.testing.assert_allclose(r.gradient[5], fd.gradient[5 : 5 + n].mean(), rtol=1e-12)
        np.testing.assert_allclose(r.depth[5], fd.depth[5 : 5 + n].mean(), rtol=1e-12)
    assert np.std(gr.moving_average_gradient(z, t, 40).gradient) < np.std(fd.gradient) / 5


def test_thesis_parabola_peak_by_every_method():
    # eq. 6.2–6.3: peak −dT/dz = 0.225 °C/m at 15 m
    ds = ctdkit.datasets.load("thesis-parabola")
    z, t = ds["depth"].values, ds["temperature"].values
    # tolerances at what each method achieves: the first difference is exact up to the
    # parabola's curvature over one 0.05 m step; a 10-point window and 1.6 m bins smooth
    # the peak by their width squared (0.0008 °C/m), and a bin pair sits up to a bin from
    # the peak
    tol = {"diff": (1e-6, 0.03), "moving-average": (3e-5, 1e-9), "bin": (1e-3, 0.63)}
    for name, r in _methods(z, t).items():
        assert r.max_gradient == pytest.approx(0.225, abs=tol[name][0]), name
        assert r.z_max_gradient == pytest.approx(15.0, abs=tol[name][1]), name


def test_many_casts_and_all_nan_cast():
    z = np.arange(0.0, 20.0, 0.5)
    t = np.stack([20 - 0.1 * z, 20 - 0.2 * z, np.full(z.size, np.nan)])
    for r in _methods(z, t).values():
        np.testing.assert_allclose(r.max_gradient[:2], [0.1, 0.2], rtol=1e-9)
        assert np.isnan(r.max_gradient[2]) and np.isnan(r.z_max_gradient[2])


def test_gradient_error_paths():
    with pytest.raises(ValueError, match="window must be a positive integer"):
        gr.moving_average_gradient([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], 0)
    with pytest.raises(ValueError, match="window must be at most the number of first diff"):
        gr.moving_average_gradient([0.0, 1.0, 2.0], [1.0, 2.0, 3.0], 5)
    with pytest.raises(ValueError, match="spacing must be finite and > 0; found -1"):
        gr.bin_gradient([0.0, 1.0], [1.0, 2.0], -1)
    with pytest.raises(ValueError, match=r"depth must broadcast.*\(3,\); found \(2,\)"):
        gr.first_difference([0.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="temperature needs at least 1 values"):
        gr.first_difference([], [])


# --- Dataset layer ---------------------------------------------------------------------------


def test_vertical_gradient_dataset_and_accessor():
    ds = ctdkit.datasets.load("thesis-parabola")
    g = ds.ctd.gradient("moving-average", window=20)
    assert g["gradient"].dims == ("level",)
    assert g["depth"].dims == ("level",)
    np.testing.assert_array_equal(g["dtdz"].values, -g["gradient"].values)
    assert g.attrs["gradient_method"] == "moving-average" and g.attrs["gradient_window"] == 20
    assert "moving average over 20 points" in g.attrs["history"]
    assert float(g["max_gradient"]) == pytest.approx(0.225, abs=1e-4)  # 20-point smoothing


def test_vertical_gradient_stack_of_casts():
    ds = ctdkit.datasets.load("time-varying")
    g = ctdkit.vertical_gradient(ds, "bin", spacing=1.0)
    assert g["max_gradient"].dims == ("cast",)
    assert "elapsed_time" in g.coords
    # 1 m bins: the maximum sits within half a bin of the true peak (0.496 m achieved)
    np.testing.assert_allclose(g["z_max_gradient"], ds["z_max_gradient_true"], atol=0.5)


def test_vertical_gradient_uses_flags_and_picks_the_down_leg():
    z = np.r_[np.arange(0, 30, 0.15), np.arange(29.85, -0.01, -0.15)]
    t = np.where(np.arange(z.size) < 200, 20 - 0.2 * z, 20 - 0.1 * z)  # up-leg differs
    t[50] += 3.0
    ds = ctdkit.make_profile(depth=z, temperature=t)
    with pytest.warns(ctdkit.CtdkitWarning, match="2 °C/m rule"):  # the legs differ: 50 % flagged
        flagged = ctdkit.despike(ds)
    g = ctdkit.vertical_gradient(flagged, "diff")  # leg='auto' → down-leg
    np.testing.assert_allclose(g["gradient"].values[np.isfinite(g["gradient"].values)], 0.2)
    assert "prepared down leg" in g.attrs["history"]  # ctdkit.prepare: the down leg
    up = ctdkit.vertical_gradient(ds, "bin", leg="up")
    np.testing.assert_allclose(up["gradient"].values, 0.1)
    spiky = ctdkit.vertical_gradient(ds, "diff")  # no flags: the spike shows
    assert float(spiky["max_gradient"]) > 10


def test_vertical_gradient_error_paths():
    ds = ctdkit.datasets.load("thesis-parabola")
    with pytest.raises(
        ValueError, match="method must be one of 'auto', 'diff', 'moving-average', 'bin'"
    ):
        ctdkit.vertical_gradient(ds, "spline")
    with pytest.raises(ValueError, match="leg must be one of 'auto', 'all', 'down', 'up'"):
        ctdkit.vertical_gradient(ds, leg="sideways")
    with pytest.raises(ValueError, match="leg='down' needs one raw cast"):
        ctdkit.vertical_gradient(ds, leg="down")


def test_large_moving_average_windows_lower_the_peak_fig_4_6():
    # §4.2.1 / fig. 4.6: "the value of the peak of the gradient is smaller for the last three
    # filters" (40, 50, 60 points vs 10, 20, 30), on 0.15 m sampling with eq. 5.4 noise
    prof = ctdkit.datasets.analytic("logistic")
    z = np.arange(0.0, 30.0, 0.15)
    rng = np.random.default_rng(0)
    t = prof.temperature(z) + 0.2 * rng.uniform(0, 1, z.size) * (-prof.gradient(z))
    peak = {n: gr.moving_average_gradient(z, t, n).max_gradient for n in (10, 20, 30, 40, 50, 60)}
    assert max(peak[n] for n in (40, 50, 60)) < min(peak[n] for n in (10, 20, 30))
    assert peak[60] < 0.5 * float(prof.max_gradient())


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    spacing=st.sampled_from([0.25, 1.0, 1.6]),
    gaps=st.booleans(),
)
def test_bin_gradient_max_center_is_thermocline_depth(seed, spacing, gaps):
    # one definition of the binned-gradient maximum: label='center' gives, bit for bit, what
    # thermocline_depth (rLakeAnalyzer thermo.depth, refine=False) reports
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 150))
    z = np.cumsum(rng.uniform(0.01, 1.5, (3, m)), axis=-1)
    t = 20 - 5 * np.tanh((z - rng.uniform(0, 40)) / rng.uniform(0.5, 5))
    t += rng.normal(0, 0.05, z.shape)
    if gaps:
        t[rng.random(t.shape) < 0.1] = np.nan
    zt, gt = ctdkit.thermocline_depth(z, t, spacing=spacing)
    zc, gc = gr.bin_gradient_max(z, t, spacing, label="center")
    np.testing.assert_array_equal(zc, zt)
    np.testing.assert_array_equal(gc, gt)


def test_bin_gradient_max_mean_is_vertical_gradient_maximum():
    ds = ctdkit.datasets.load("thesis-parabola")
    g = ctdkit.vertical_gradient(ds, "bin", spacing=1.6)
    z, gmax = gr.bin_gradient_max(ds["depth"].values, ds["temperature"].values, 1.6)
    assert (z, gmax) == (float(g["z_max_gradient"]), float(g["max_gradient"]))
    # the labels differ by the offset of the sample mean from the bin centre
    zc, gc = gr.bin_gradient_max(ds["depth"].values, ds["temperature"].values, 1.6, label="center")
    assert abs(zc - z) <= 0.8 and np.isfinite(gc)


def test_bin_gradient_center_labels_and_bad_label():
    z = np.array([0.1, 0.2, 1.9, 2.5])  # unevenly filled bins: mean depths 0.15, 1.9, 2.5
    t = 20 - 0.5 * z
    mean = gr.bin_gradient(z, t, 1.0)
    center = gr.bin_gradient(z, t, 1.0, label="center")
    np.testing.assert_allclose(mean.depth, [1.025, 2.2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(mean.gradient, 0.5, rtol=1e-12)  # exact for a linear profile
    np.testing.assert_allclose(center.depth, [1.0, 2.0], rtol=0, atol=1e-12)
    # (19.925 - 19.05) °C over 1 m, (19.05 - 18.75) °C over 1 m
    np.testing.assert_allclose(center.gradient, [0.875, 0.3], rtol=1e-12)
    with pytest.raises(ValueError, match="label must be one of"):
        gr.bin_gradient(z, t, label="centre")
