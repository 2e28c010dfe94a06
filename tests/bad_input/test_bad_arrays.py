"""Kernels on bad arrays: shapes, NaN/inf in any channel, float32, huge and tiny values.

Each case either raises ValueError/TypeError naming the argument and what was
expected, or gives a documented, deterministic result; never a bare numpy error.
"""

from __future__ import annotations

import numpy as np
import pytest

import ctdkit
from ctdkit import binning, gradient, legs, qc
from ctdkit.esc import replay
from ctdkit.fit import fit_thermocline

Z = np.arange(0.0, 21.0)
T = 20.0 - 0.5 * Z  # linear: G = 0.5 °C/m everywhere

GRADIENTS = {
    "diff": gradient.first_difference,
    "moving-average": lambda z, t: gradient.moving_average_gradient(z, t, window=3),
    "bin": gradient.bin_gradient,
}
QC = {
    "despike": lambda t: qc.despike_array(t, 0.1 * np.arange(np.size(t))),
    "wild_edit": qc.wild_edit_array,
    "median_mad": qc.median_mad_array,
}


# ---------------------------------------------------------------- shapes and types
@pytest.mark.parametrize("name", GRADIENTS)
def test_gradient_bad_shapes_and_types(name):
    f = GRADIENTS[name]
    with pytest.raises(
        ValueError, match=r"temperature needs at least 1 values.*found shape \(0,\)"
    ):
        f([], [])
    with pytest.raises(
        ValueError, match=r"depth must broadcast to the shape of temperature \(3, 5\)"
    ):
        f(Z, np.ones((3, 5)))
    with pytest.raises(TypeError, match="depth must be numeric array_like; found str"):
        f("deep", T)
    with pytest.raises(TypeError, match="temperature must be numeric array_like"):
        f(Z, [{"a": 1}] * Z.size)


@pytest.mark.parametrize("name", QC)
def test_qc_bad_shapes(name):
    with pytest.raises(ValueError, match="needs at least 1 values"):
        QC[name](np.zeros(0))
    with pytest.raises(TypeError, match="must be numeric array_like"):
        QC[name]("abc")


def test_argument_checks_name_the_argument():
    with pytest.raises(
        ValueError, match=r"depth range 0…1e\+09 m at spacing 1 m needs 1e\+09 bins"
    ):
        binning.bin_average_array(np.r_[Z, 1e9], np.r_[T, 0.0])  # one garbage depth
    with pytest.raises(ValueError, match="spacing must be finite and > 0; found nan"):
        binning.bin_edges(Z, float("nan"))
    with pytest.raises(ValueError, match="stop must be a finite depth"):
        binning.bin_edges(Z, 1.0, stop=float("inf"))
    with pytest.raises(ValueError, match="start must be a finite depth"):
        binning.bin_edges(Z, 1.0, start=float("nan"))
    with pytest.raises(ValueError, match="evenly spaced"):
        binning.bin_index(Z, [0.0, 1.0, 5.0])
    with pytest.raises(ValueError, match=r"index must be in -1…1 .* found 0…5"):
        binning.bin_mean(np.array([0, 5]), np.zeros(2), 2)  # numba would write out of bounds
    with pytest.raises(ValueError, match="depth has no finite value"):
        binning.bin_edges([np.nan, np.inf])
    for window in (0, -3, 2.5, "a", True):
        with pytest.raises(ValueError, match="median_window must be an integer >= 1"):
            legs.find_legs(Z, median_window=window)
    with pytest.raises(ValueError, match="depth must be 1-dimensional; found shape"):
        legs.find_legs(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="max_run must be a positive integer"):
        qc.despike_array(T, Z, max_run=1.5)
    with pytest.raises(ValueError, match="max_dt must be finite and > 0; found nan"):
        qc.despike_array(T, Z, max_dt=float("nan"))
    with pytest.raises(ValueError, match="window must be an odd integer >= 3"):
        qc.median_mad_array(T, window=4)
    with pytest.raises(ValueError, match="block must be an integer >= 2"):
        qc.wild_edit_array(T, block=1)
    with pytest.raises(ValueError, match="latitude must be within"):
        ctdkit.pressure_to_depth([10.0], float("nan"))
    with pytest.raises(ValueError, match="window must be at most the number of first differences"):
        gradient.moving_average_gradient([0.0, 1.0], [1.0, 2.0], window=3)


# ---------------------------------------------------------------- NaN / inf in any channel
@pytest.mark.parametrize("name", GRADIENTS)
@pytest.mark.parametrize("channel", ["depth", "temperature"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_gradient_skips_non_finite_samples_in_any_channel(name, channel, bad):
    z, t = Z.copy(), T.copy()
    (z if channel == "depth" else t)[[4, 11]] = bad
    r = GRADIENTS[name](z, t)
    g = r.gradient[np.isfinite(r.gradient)]
    np.testing.assert_allclose(g, 0.5, rtol=1e-12)  # still exact on a linear profile
    assert np.isfinite(r.depth[np.isfinite(r.gradient)]).all()


@pytest.mark.parametrize("name", QC)
def test_qc_flags_non_finite_as_missing_only(name):
    t = T.copy()
    t[[3, 9]] = [np.nan, np.inf]
    r = QC[name](t)
    assert qc.decode_flags(r.flags)["missing"].tolist() == [i in (3, 9) for i in range(t.size)]


def test_all_nan_inputs_are_deterministic():
    nan = np.full(Z.size, np.nan)
    for f in GRADIENTS.values():
        r = f(Z, nan)
        assert np.isnan(r.max_gradient) and np.isnan(r.z_max_gradient)
    for f in QC.values():
        assert f(nan).counts["missing"] == Z.size
    assert legs.find_legs(nan).n_legs == 0
    fit = fit_thermocline(Z, nan)
    assert not fit.success and fit.message.startswith("too few points")


# ---------------------------------------------------------------- float32, huge, tiny
@pytest.mark.parametrize("name", GRADIENTS)
def test_gradient_float32_equals_float64(name):
    r64 = GRADIENTS[name](Z, T)
    r32 = GRADIENTS[name](Z.astype(np.float32), T.astype(np.float32))
    assert r32.gradient.dtype == np.float64
    np.testing.assert_allclose(r32.gradient, r64.gradient, rtol=1e-6)


@pytest.mark.parametrize("name", GRADIENTS)
@pytest.mark.parametrize("scale", [1e-150, 1e150])
def test_gradient_scales_with_huge_and_tiny_temperatures(name, scale):
    r = GRADIENTS[name](Z, T * scale)
    np.testing.assert_allclose(r.gradient, 0.5 * scale, rtol=1e-12)


def test_tiny_depth_steps_and_constant_temperature():
    r = gradient.first_difference(Z * 1e-300, T)
    np.testing.assert_allclose(r.gradient, 0.5e300, rtol=1e-12)
    flat = gradient.first_difference(Z, np.full(Z.size, 7.0))
    assert flat.max_gradient == 0.0 and not np.signbit(flat.max_gradient)  # no -0.0


def test_qc_huge_values_are_flagged_not_overflowed():
    x = 10 + 0.01 * np.sin(np.arange(200.0))
    x[[50, 120]] = [1e200, -1e300]
    assert np.flatnonzero(qc.wild_edit_array(x).flags).tolist() == [50, 120]
    assert np.flatnonzero(qc.median_mad_array(x).flags).tolist() == [50, 120]


@pytest.mark.parametrize("where", [0, -1])
def test_median_mad_flags_a_spike_in_the_first_or_last_sample(where):
    x = np.linspace(20.0, 18.0, 50)
    x[where] += 5.0  # odd reflection used to pivot on it and flag its neighbours instead
    assert np.flatnonzero(qc.median_mad_array(x).flags).tolist() == [where % 50]


def test_qc_float32_equals_float64():
    x = (10 + np.sin(np.arange(300.0) / 7)).astype(np.float32)
    x[[40, 200]] += 5
    for f in QC.values():
        assert f(x).flags.tolist() == f(x.astype(np.float64)).flags.tolist()


def test_binning_float32_huge_and_tiny():
    r = binning.bin_average_array(Z.astype(np.float32), T.astype(np.float32), 2.0)
    assert r.mean.dtype == np.float64 and r.count.sum() == Z.size
    big = binning.bin_average_array(Z, T * 1e300, 2.0)
    np.testing.assert_allclose(big.mean, binning.bin_average_array(Z, T, 2.0).mean * 1e300)
    small = binning.bin_average_array(Z * 1e-300, T, 1e-300)
    assert small.count.sum() == Z.size


def test_pressure_to_depth_non_finite_pressure_gives_nan_without_warning():
    d = ctdkit.pressure_to_depth([np.inf, np.nan, 100.0], 45.0)
    assert np.isnan(d[:2]).all() and 98 < d[2] < 100


# ---------------------------------------------------------------- fits and ESC
def test_fit_bad_inputs():
    with pytest.raises(ValueError, match="temperature needs at least 1 values"):
        fit_thermocline([], [])
    with pytest.raises(ValueError, match="same number of levels"):
        fit_thermocline(Z, T[:5])
    one = fit_thermocline([1.0], [2.0])  # used to raise IndexError from deep inside numpy
    assert not one.success and one.message.startswith("too few points")
    flat = fit_thermocline(Z, np.full(Z.size, 7.0))
    assert not flat.success and flat.message.startswith("no thermocline")
    z = np.linspace(0, 50, 101)
    t = (20 - 10 / (1 + np.exp(-(z - 20) / 2))).astype(np.float32)
    ok = fit_thermocline(z.astype(np.float32), t)
    assert ok.success and ok.params["z_max_gradient"] == pytest.approx(20.0, abs=1e-3)
    # heights instead of depths: a clear error, not "no thermocline"
    with pytest.raises(
        ValueError,
        match=r"depth must be positive down \[m\]; found every "
        r"depth <= 0 \(deepest 0 m\)",
    ):
        fit_thermocline(-z, t)
    # a cast spanning less than one 1 m bin: no traceback from inside numpy
    assert isinstance(fit_thermocline(z * 1e-4, t).message, str)
    assert np.isnan(ctdkit.thermocline_depth(z * 1e-4, t)[0])


def test_esc_bad_inputs():
    with pytest.raises(ValueError, match="duration must be (finite and )?> 0"):
        replay("thesis-parabola", duration=float("nan"))
    with pytest.raises(ValueError, match="start_depth must be a finite depth"):
        replay("thesis-parabola", duration=10, start_depth=float("inf"))
    with pytest.raises(ValueError, match="unknown built-in profile 'nope'"):
        replay("nope", duration=10)
    z = np.linspace(0, 30, 61)
    empty = ctdkit.make_profile(depth=z, temperature=np.full(z.size, np.nan))
    with pytest.raises(ValueError, match="fewer than 2 samples with finite depth and temperature"):
        replay(empty, duration=10)


# ---------------------------------------------------------------- trackers
def test_trackers_bad_inputs():
    from ctdkit.esc import ESCConfig
    from ctdkit.trackers import TRACKERS, make_tracker, track
    from ctdkit.trackers.base import LegBins, check_limits

    cfg = ESCConfig(dt=0.05)
    with pytest.raises(ValueError, match="tracker must be one of 'esc'"):
        make_tracker("nope")
    with pytest.raises(ValueError, match="z_top must be shallower than z_bottom"):
        check_limits(10.0, 5.0)
    for name in TRACKERS:  # NaN start used to give NaN metrics silently
        with pytest.raises(ValueError, match="start_depth must be a finite depth"):
            track("gaussian", make_tracker(name, cfg), cfg, duration=5, start_depth=float("nan"))
    bins = LegBins(1.0)  # inf depth used to raise OverflowError from math.floor
    assert [bins.add(z, 1.0) for z in (0.2, np.inf, np.nan, 1.5)] == [None, None, None, (0.5, 1.0)]
    assert bins.add(2.5, np.nan) is None and bins.leg().gradient.tolist() == [1.0, 1.0]
