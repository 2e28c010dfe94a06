"""Thermocline models, the batched fitter, fit_thermocline, descriptors and ``ctdkit fit``."""

from __future__ import annotations

import json
import warnings
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit import datasets, fit_thermocline, mixed_layer_depth, thermocline_depth
from ctdkit.analytic import SigmoidProfile
from ctdkit.exceptions import CtdkitError
from ctdkit.fit import JSON_KEYS, ThermoclineFit, fitted_dataset
from ctdkit.thermocline import MODELS, cubic_max_gradient, fit_arrays, initial_guess
from ctdkit.thermocline.api import JSON_EXTRA
from ctdkit.thermocline.batch import status_messages

SIX = MODELS["six-parameter"]


def six_pub(**kw):
    base = dict(
        surface_temperature=25.0,
        gradient_above=0.01,
        max_gradient=0.5,
        gradient_below=0.02,
        z_top=10.0,
        z_max_gradient=22.0,
        z_bottom=30.0,
    )
    base.update(kw)
    return np.array([[base[k] for k in SIX.params]])


# ----------------------------------------------------------------------------- models
@pytest.mark.parametrize("name", ["six-parameter", "three-layer", "tanh", "logistic"])
def test_jacobian_matches_finite_differences(name):
    m = MODELS[name]
    pubs = {
        "six-parameter": six_pub(),
        "three-layer": np.array([[20.0, 12.3, 27.7, 0.01, 0.4, 0.02]]),
        "tanh": np.array([[20.0, 0.01, 0.02, 5.0, 20.0, 2.0]]),
        "logistic": np.array([[20.0, 0.01, 0.02, 5.0, 20.0, 2.0]]),
    }
    theta = m.from_public(pubs[name])
    z = np.linspace(0.137, 59.9, 157)[None, :]  # no level on a kink
    f, jac = m.evaluate(z, theta)
    for j in range(theta.shape[1]):
        e = 1e-6
        tp, tm = theta.copy(), theta.copy()
        tp[:, j] += e
        tm[:, j] -= e
        num = (m.evaluate(z, tp)[0] - m.evaluate(z, tm)[0]) / (2 * e)
        np.testing.assert_allclose(jac[:, j], num, atol=2e-5)
    np.testing.assert_allclose(f, m.temperature(z, **m._kw(pubs[name])), atol=1e-12)


@pytest.mark.parametrize("compiled", [False, True])
def test_fused_six_parameter_normal_equations_match_the_jacobian(compiled):
    # the one-pass kernel (numba or its plain-Python twin) equals J^T W J, J^T W r of evaluate()
    from ctdkit.thermocline import models as th

    kernel = th._six_normal_equations_numba if compiled else th._six_normal_equations
    if kernel is None:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(3)
    # levels in the mixed layer, the thermocline and the deep layer (the kernel sums the
    # layers apart), two of them exactly on the kinks z_top = 10 and z_bottom = 30
    z = np.linspace(0.137, 59.9, 57)
    z = np.broadcast_to(np.sort(np.concatenate([z[:-2], [10.0, 30.0]])), (3, 57))
    pub = np.concatenate([six_pub(), six_pub(z_top=2.0), six_pub(z_max_gradient=28.0)])
    assert ((z < pub[:, 4:5]).sum(-1) >= 2).all() and ((z > pub[:, 6:7]).sum(-1) >= 2).all()
    theta = SIX.from_public(pub)
    t = SIX.temperature(z, **SIX._kw(pub)) + rng.normal(0, 0.05, z.shape)
    w = rng.uniform(0, 2, z.shape) * (rng.uniform(size=z.shape) > 0.2)
    rows = np.array([2, 0])
    cost, a, g = np.empty(2), np.empty((2, 7, 7)), np.empty((2, 7))
    kernel(z, t, w, rows, theta[rows], cost, a, g)
    f, jac = SIX.evaluate(z[rows], theta[rows])
    r = f - t[rows]
    np.testing.assert_allclose(cost, (w[rows] * r**2).sum(-1), rtol=1e-12)
    np.testing.assert_allclose(a, np.einsum("nim,nm,njm->nij", jac, w[rows], jac), rtol=1e-10)
    np.testing.assert_allclose(g, np.einsum("nim,nm,nm->ni", jac, w[rows], r), rtol=1e-10)


@pytest.mark.parametrize("compiled", [False, True])
def test_fused_tanh_normal_equations_match_the_jacobian(compiled):
    # the one-pass tanh kernel (the sigmoid peak's fit) equals J^T W J, J^T W r of evaluate()
    from ctdkit.thermocline import models as th

    kernel = th._tanh_normal_equations_numba if compiled else th._tanh_normal_equations
    if kernel is None:
        pytest.skip("numba not installed")
    mdl = MODELS["tanh"]
    rng = np.random.default_rng(3)
    z = np.broadcast_to(np.linspace(0.137, 59.9, 57), (3, 57))
    pub = np.array(
        [[20.0, 0.01, 0.03, 4.0, c, h] for c, h in ((15.0, 1.0), (30.0, 4.0), (45, 0.3))]
    )
    theta = mdl.from_public(pub)
    t = mdl.temperature(z, **mdl._kw(pub)) + rng.normal(0, 0.05, z.shape)
    w = rng.uniform(0, 2, z.shape) * (rng.uniform(size=z.shape) > 0.2)
    rows = np.array([2, 0, 1])
    cost, a, g = np.empty(3), np.empty((3, 6, 6)), np.empty((3, 6))
    kernel(z, t, w, rows, theta[rows], cost, a, g)
    f, jac = mdl.evaluate(z[rows], theta[rows])
    r = f - t[rows]
    np.testing.assert_allclose(cost, (w[rows] * r**2).sum(-1), rtol=1e-12)
    np.testing.assert_allclose(a, np.einsum("nim,nm,njm->nij", jac, w[rows], jac), rtol=1e-10)
    np.testing.assert_allclose(g, np.einsum("nim,nm,nm->ni", jac, w[rows], r), rtol=1e-10)


def test_compiled_cast_loop_equals_the_batched_loop(monkeypatch):
    # the compiled per-cast Levenberg-Marquardt (six-parameter, linear loss) takes the same
    # steps as the batched numpy loop: same fits to rounding, same iterations and status
    from ctdkit.thermocline import solver

    if not solver.CAST_LOOP:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(11)
    z = np.arange(0.0, 120.0)
    zc, h = rng.uniform(20, 90, 40), rng.uniform(1, 6, 40)
    t = 20 - 0.005 * z - 4 / (1 + np.exp(-(z - zc[:, None]) / h[:, None]))
    t = t + rng.normal(0, 0.01, t.shape)
    fits = []
    for compiled in (True, False):
        monkeypatch.setattr(solver, "COMPILED_LOOP", compiled)
        fits.append(fit_arrays(z, t))
    a, b = fits
    assert a.success.all()
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.n_iter, b.n_iter)
    np.testing.assert_allclose(a.values, b.values, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(a.rmse, b.rmse, rtol=1e-9)


@pytest.mark.parametrize("name", ["six-parameter", "tanh", "logistic"])
def test_gradient_is_minus_dtdz(name):
    m = MODELS[name]
    pub = six_pub() if name == "six-parameter" else np.array([[20.0, 0.01, 0.03, 5.0, 20.0, 2.0]])
    z = np.linspace(0.0, 60.0, 6001)[None, :]
    t = m.temperature(z, **m._kw(pub))[0]
    g = m.gradient(z, **m._kw(pub))[0]
    np.testing.assert_allclose(-np.gradient(t, z[0])[1:-1], g[1:-1], atol=2e-3)


def test_six_parameter_peaks_at_z_max_and_is_continuous():
    z = np.linspace(0, 60, 60001)[None, :]
    kw = SIX._kw(six_pub())
    g = SIX.gradient(z, **kw)[0]
    assert z[0, np.argmax(g)] == pytest.approx(22.0, abs=1e-3)
    assert g.max() == pytest.approx(0.5)
    assert g[z[0] < 10].max() == pytest.approx(0.01)  # gradient above
    assert g[z[0] > 30].min() == pytest.approx(0.02)  # gradient below
    t = SIX.temperature(z, **kw)[0]
    assert np.abs(np.diff(t)).max() <= 0.5 * 1e-3 + 1e-9  # continuous in T: |dT| <= G_max dz


def test_three_layer_is_piecewise_linear():
    m = MODELS["three-layer"]
    pub = np.array([[20.0, 10.0, 20.0, 0.01, 0.5, 0.05]])
    t = m.temperature(np.array([[0.0, 10.0, 20.0, 30.0]]), **m._kw(pub))[0]
    np.testing.assert_allclose(t, [20.0, 19.9, 14.9, 14.4])


def test_get_model_lists_choices():
    with pytest.raises(ValueError, match="model must be one of 'six-parameter'"):
        fit_arrays([0, 1], [1, 2], model="seven-parameter")


# --------------------------------------------------- noise-free built-ins: 1 % recovery
def _fit_builtin(name, model, **kw):
    return fit_thermocline(datasets.load(name), model=model, window=None, **kw)


def test_thesis_parabola_three_parameter_recovers_eq_6_2():
    # thesis eq. 6.2: G = -((z-15)^2 - 15^2)/1000, i.e. a=1, b=-30, c=0; peak 0.225 °C/m at 15 m
    fit = _fit_builtin("thesis-parabola", "three-parameter")
    p = fit.params
    assert p["a"] == pytest.approx(1.0, rel=0.01)
    assert p["b"] == pytest.approx(-30.0, rel=0.01)
    assert p["c"] == pytest.approx(0.0, abs=0.01 * 30)
    assert p["z_max_gradient"] == pytest.approx(15.0, rel=0.01)
    assert p["max_gradient"] == pytest.approx(0.225, rel=0.01)
    assert p["surface_temperature"] == pytest.approx(30.0, rel=0.01)


@pytest.mark.parametrize(
    ("name", "truth"),
    [
        # thesis parabola (eq. 6.2) = six-parameter with zero layer gradients, top 0, bottom 30
        ("thesis-parabola", dict(z_max_gradient=15.0, max_gradient=0.225, z_bottom=30.0)),
        # asymmetric parabola (§7.1.3): peak 0.225 at 12 m, zero at 0 and 20 m
        (
            "asymmetric",
            dict(z_max_gradient=12.0, max_gradient=0.225, z_bottom=20.0, surface_temperature=30.0),
        ),
    ],
)
def test_six_parameter_recovers_builtin(name, truth):
    fit = _fit_builtin(name, "six-parameter")
    assert fit.success
    for k, v in truth.items():
        assert fit.params[k] == pytest.approx(v, rel=0.01), k
    assert fit.params["z_top"] == pytest.approx(0.0, abs=0.01 * truth["z_max_gradient"])
    assert abs(fit.params["gradient_above"]) < 0.01 * truth["max_gradient"]
    assert abs(fit.params["gradient_below"]) < 0.01 * truth["max_gradient"]


def test_gaussian_peak_by_three_parameter():
    # §7.1.2: Gaussian gradient, peak 0.225 °C/m at 15 m
    fit = _fit_builtin("gaussian", "three-parameter")
    assert fit.params["z_max_gradient"] == pytest.approx(15.0, rel=0.01)
    assert fit.params["max_gradient"] == pytest.approx(0.225, rel=0.01)


def test_time_varying_batch_three_parameter():
    # eq. 7.1-7.5: a(t), b(t), c(t) per cast; peak from 12 m (0.180) to 18 m (0.259)
    ds = datasets.load("time-varying")
    fit = fit_thermocline(ds, model="three-parameter", window=None)
    assert fit.is_batch and fit.params["a"].shape == (ds.sizes["cast"],)
    prof = datasets.analytic("time-varying")
    a, b, c = prof.coefficients(ds["elapsed_time"].values)
    np.testing.assert_allclose(fit.params["a"], a, rtol=0.01)
    np.testing.assert_allclose(fit.params["b"], b, rtol=0.01)
    np.testing.assert_allclose(fit.params["c"], c, atol=0.3)
    np.testing.assert_allclose(fit.params["z_max_gradient"], ds["z_max_gradient_true"], rtol=0.01)
    np.testing.assert_allclose(fit.params["max_gradient"], ds["max_gradient_true"], rtol=0.01)


@pytest.mark.parametrize("kind", ["tanh", "logistic"])
def test_sigmoid_models_recover_builtin(kind):
    ds = datasets.load(kind)
    fit = _fit_builtin(kind, kind)
    prof = datasets.analytic(kind)
    p = fit.params
    assert p["z_center"] == pytest.approx(prof.z0, rel=0.01)
    assert p["scale"] == pytest.approx(prof.h, rel=0.01)
    assert p["delta_t"] == pytest.approx(prof.delta_t, rel=0.01)
    assert p["gradient_mixed"] == pytest.approx(prof.g_mixed, rel=0.01)
    assert p["gradient_deep"] == pytest.approx(prof.g_deep, rel=0.01)
    assert p["surface_temperature"] == pytest.approx(prof.t0, rel=0.01)
    assert p["z_bottom"] - p["z_top"] == pytest.approx(ds.attrs["true_span"], rel=0.01)
    assert p["z_max_gradient"] == pytest.approx(ds.attrs["true_z_max_gradient"], rel=0.01)
    assert p["max_gradient"] == pytest.approx(ds.attrs["true_max_gradient"], rel=0.01)


def test_tanh_and_logistic_are_the_same_family():
    # (1 + tanh(x))/2 = 1/(1 + exp(-2x)): the logistic scale is half the tanh scale
    t = _fit_builtin("tanh", "tanh").params
    lg = _fit_builtin("tanh", "logistic").params
    assert lg["scale"] == pytest.approx(t["scale"] / 2, rel=1e-6)


def test_three_layer_on_builtin_uses_cubic_for_peak():
    fit = _fit_builtin("thesis-parabola", "three-layer")
    assert fit.success
    # §4.2.2: the cubic between the fitted top and bottom gives the peak of eq. 6.2
    assert fit.params["z_max_gradient"] == pytest.approx(15.0, rel=0.01)
    assert fit.params["max_gradient"] == pytest.approx(0.225, rel=0.01)
    assert fit.params["z_top"] < 15 < fit.params["z_bottom"]


# --------------------------------------------------------------- noisy random casts
def _random_six(n, rng):
    """Six-parameter thermoclines: depths 5-150 m, spans 3-40 m, peaks 0.05-2 °C/m."""
    zm = rng.uniform(5, 150, n)
    span = rng.uniform(3, 40, n)
    gmax = rng.uniform(0.05, 2.0, n)
    frac = rng.uniform(0.3, 0.7, n)
    zt = np.maximum(zm - frac * span, 0.5)
    zb = zm + (1 - frac) * span
    pub = np.stack(
        [
            np.full(n, 25.0),
            rng.uniform(0, 0.02, n),
            gmax,
            rng.uniform(0, 0.02, n),
            zt,
            zm,
            zb,
        ],
        axis=-1,
    )
    z = np.arange(0.0, 200.25, 0.5)
    zz = np.broadcast_to(z, (n, z.size)).copy()
    t = SIX.temperature(zz, **SIX._kw(pub))
    # casts of different lengths share the batch (NaN-padded)
    stop = np.minimum(z.size, ((zb + rng.uniform(15, 50, n)) / 0.5).astype(int))
    for i in range(n):
        zz[i, stop[i] :] = np.nan
    return zz, t, pub


def test_noisy_random_thermoclines_six_parameter():
    # issue 5: sigma = 0.01 °C on a 0.5 m grid; z_max within 0.25 m and G_max within 10 %
    # for >= 95 % of 200 random thermoclines
    rng = np.random.default_rng(20261212)
    z, t, pub = _random_six(200, rng)
    noisy = t + rng.normal(0.0, 0.01, t.shape)
    fit = fit_arrays(z, noisy, "six-parameter", min_delta_t=0.1)
    names = fit.names
    zmax = fit.values[:, names.index("z_max_gradient")]
    gmax = fit.values[:, names.index("max_gradient")]
    ok = (np.abs(zmax - pub[:, 5]) < 0.25) & (np.abs(gmax / pub[:, 2] - 1) < 0.10)
    assert ok.mean() >= 0.95, ok.mean()
    assert fit.success.mean() >= 0.98


def test_noisy_random_sigmoids_tanh():
    rng = np.random.default_rng(7)
    n = 100
    z = np.arange(0.0, 200.25, 0.5)
    z0 = rng.uniform(5, 150, n)
    span = rng.uniform(3, 40, n)
    gmax = rng.uniform(0.05, 2.0, n)
    h = span / SigmoidProfile.span_factor("tanh")
    prof = SigmoidProfile(
        kind="tanh",
        z0=z0[:, None],
        h=h[:, None],
        delta_t=(2 * h * gmax)[:, None],
        g_mixed=0.0,
        g_deep=0.0,
    )
    t = prof.temperature(z[None, :]) + rng.normal(0.0, 0.01, (n, z.size))
    fit = fit_arrays(z, t, "tanh", min_delta_t=0.1)
    zm = fit.values[:, fit.names.index("z_max_gradient")]
    gm = fit.values[:, fit.names.index("max_gradient")]
    ok = (np.abs(zm - z0) < 0.25) & (np.abs(gm / gmax - 1) < 0.10)  # G_max = ΔT/(2h)
    assert ok.mean() >= 0.95, ok.mean()


def test_stderr_matches_scatter():
    rng = np.random.default_rng(3)
    z = np.arange(0.0, 60.0, 0.5)
    t = SIX.temperature(z[None, :], **SIX._kw(six_pub(max_gradient=0.3)))[0]
    noisy = t[None, :] + rng.normal(0.0, 0.02, (300, z.size))
    fit = fit_arrays(z, noisy, "six-parameter", min_delta_t=0.1)
    i = fit.names.index("z_max_gradient")
    scatter = np.std(fit.values[:, i])
    se = np.median(fit.stderr[:, i])
    assert 0.6 < se / scatter < 1.6


# ------------------------------------------------------------------------ property
@settings(max_examples=25, deadline=None)
@given(
    zm=st.floats(8, 120),
    span=st.floats(3, 40),
    gmax=st.floats(0.05, 2.0),
    frac=st.floats(0.3, 0.7),
    seed=st.integers(0, 2**31),
)
def test_property_top_below_peak_below_bottom(zm, span, gmax, frac, seed):
    rng = np.random.default_rng(seed)
    zt = max(zm - frac * span, 0.5)
    pub = six_pub(max_gradient=gmax, z_top=zt, z_max_gradient=zm, z_bottom=zm + (1 - frac) * span)
    z = np.arange(0.0, zm + span + 40, 0.5)
    t = SIX.temperature(z[None, :], **SIX._kw(pub))[0] + rng.normal(0, 0.01, z.size)
    for model in ("six-parameter", "tanh", "three-parameter"):
        fit = fit_thermocline(z, t, model=model, min_delta_t=0.1)
        p = fit.params
        if fit.success and np.isfinite(p["z_top"]):  # NaN layers: no column description
            assert p["z_top"] < p["z_max_gradient"] < p["z_bottom"], model


# ----------------------------------------------------------------------- failures
def test_failures_do_not_stop_the_batch():
    z = np.arange(0.0, 80.0, 0.5)
    good = SIX.temperature(z[None, :], **SIX._kw(six_pub()))[0]
    flat = np.full(z.size, 20.0) + 0.001 * z
    short = np.full(z.size, np.nan)
    short[:6] = good[:6]
    fit = fit_thermocline(z, np.stack([good, flat, short]))
    assert fit.success.tolist() == [True, False, False]
    assert fit.message[0] == "converged"
    assert fit.message[1].startswith("no thermocline: temperature drop")
    assert fit.message[2].startswith("too few points: 6 valid levels")
    assert np.isnan(fit.params["z_max_gradient"][1:]).all()
    assert fit.params["z_max_gradient"][0] == pytest.approx(22.0, abs=1e-3)
    with pytest.raises(CtdkitError, match="cast 1: no thermocline"):
        fit_thermocline(z, np.stack([good, flat]), errors="raise")


def test_not_converged_is_reported():
    z = np.arange(0.0, 80.0, 0.5)
    t = SIX.temperature(z[None, :], **SIX._kw(six_pub()))[0]
    fit = fit_thermocline(z, t + 0.05 * np.sin(z), max_iter=1)
    assert not fit.success
    assert fit.message.startswith("did not converge: ") and "or 1 iterations used" in fit.message


def test_bad_arguments():
    with pytest.raises(ValueError, match="errors must be one of 'ignore', 'raise'"):
        fit_thermocline([0, 1], [1, 2], errors="warn")
    with pytest.raises(ValueError, match="loss must be one of 'linear'"):
        fit_thermocline([0, 1], [1, 2], loss="l3")
    with pytest.raises(ValueError, match="same number of levels; found depth"):
        fit_thermocline([0, 1, 2], [1, 2])
    with pytest.raises(TypeError, match="temperature is missing"):
        fit_thermocline([0, 1, 2])
    with pytest.raises(ValueError, match="no variable 'temperature_2'"):
        fit_thermocline(datasets.load("tanh"), variable="temperature_2")
    with pytest.raises(ValueError, match="bin_size must be finite and > 0"):
        fit_thermocline(datasets.load("tanh"), bin_size=0)


# ------------------------------------------------------------- robust loss, weights
def test_robust_loss_resists_spikes():
    z = np.arange(0.0, 60.0, 0.5)
    t = SIX.temperature(z[None, :], **SIX._kw(six_pub()))[0]
    spiky = t.copy()
    spiky[[30, 41, 47, 52, 60]] += np.array([2.0, -1.5, 1.0, 2.5, -2.0])
    plain = fit_thermocline(z, spiky, max_rmse=None)
    # least squares is dragged by the spikes: off by more than 0.3 m, or no peak at all
    err_plain = abs(plain.params["z_max_gradient"] - 22.0)
    assert err_plain > 0.3 or plain.message.startswith("no maximum gradient inside")
    for loss, tol in (("soft_l1", 0.15), ("huber", 0.25), ("cauchy", 0.01)):
        robust = fit_thermocline(z, spiky, loss=loss, f_scale=0.02)
        assert abs(robust.params["z_max_gradient"] - 22.0) < tol, loss
        assert robust.params["max_gradient"] == pytest.approx(0.5, rel=0.01)


def test_zero_weights_equal_dropping_levels():
    z = np.arange(0.0, 60.0, 0.5)
    t = SIX.temperature(z[None, :], **SIX._kw(six_pub()))[0] + np.random.default_rng(1).normal(
        0, 0.01, z.size
    )
    w = np.ones_like(z)
    w[::3] = 0.0
    a = fit_thermocline(z, t, weights=w, window=None)
    tt = t.copy()
    tt[::3] = np.nan
    b = fit_thermocline(z, tt, window=None)
    assert a.params["z_max_gradient"] == pytest.approx(b.params["z_max_gradient"], rel=1e-6)


# --------------------------------------------------------------- Dataset paths, dask
def test_raw_cast_uses_down_leg_and_bins():
    z = np.r_[np.linspace(0, 60, 601), np.linspace(59.9, 0, 600)]
    t = SIX.temperature(z[None, :], **SIX._kw(six_pub()))[0]
    t[601:] += 1.0  # the up leg is different water: must be ignored
    ds = ctdkit.make_profile(depth=z, temperature=t, latitude=40.0)
    fit = fit_thermocline(ds)
    assert fit.success
    assert fit.params["z_max_gradient"] == pytest.approx(22.0, abs=0.05)
    assert fit.params["surface_temperature"] == pytest.approx(25.0, abs=0.01)


def test_stack_and_dask_give_the_same_answer():
    pytest.importorskip("dask")
    z = np.arange(0.0, 80.0, 0.5)
    rng = np.random.default_rng(5)
    casts = [
        SIX.temperature(z[None, :], **SIX._kw(six_pub(z_max_gradient=zm)))[0]
        + rng.normal(0, 0.01, z.size)
        for zm in (15.0, 20.0, 25.0, 28.0)
    ]
    ds = xr.Dataset(
        {"temperature": (("cast", "depth"), np.array(casts))},
        coords={"depth": z, "cast": [10, 11, 12, 13]},
    )
    eager = fit_thermocline(ds)
    lazy = fit_thermocline(ds.chunk({"cast": 2}))
    np.testing.assert_allclose(
        lazy.params["z_max_gradient"], eager.params["z_max_gradient"], rtol=1e-6
    )
    assert eager.cast.tolist() == [10, 11, 12, 13]
    out = eager.to_dataset()
    assert out["z_max_gradient"].dims == ("cast",)
    assert out["cast"].values.tolist() == [10, 11, 12, 13]
    assert out["z_max_gradient"].attrs["units"] == "m"
    assert "z_max_gradient_stderr" in out
    assert eager.predict(z).shape == (4, z.size)
    assert eager.gradient([22.0]).shape == (4, 1)
    assert isinstance(eager.summary(), list) and len(eager.summary()) == 4


def test_single_result_is_frozen_with_scalars():
    fit = fit_thermocline(datasets.load("asymmetric"), window=None)
    assert isinstance(fit, ThermoclineFit)
    assert isinstance(fit.params["z_max_gradient"], float)
    assert isinstance(fit.success, bool) and isinstance(fit.n, int)
    with pytest.raises(AttributeError):
        fit.rmse = 0.0  # type: ignore[misc]
    assert fit.predict(12.0) == pytest.approx(datasets.analytic("asymmetric").temperature(12.0))
    assert fit.gradient(12.0) == pytest.approx(0.225, rel=1e-4)
    assert set(JSON_KEYS["six-parameter"]) < set(fit.summary())
    out = fitted_dataset(datasets.load("asymmetric"), fit)
    assert "temperature_fit" in out and out["z_max_gradient"].ndim == 0


# --------------------------------------------------------------------- descriptors
def test_mixed_layer_depth_de_boyer_montegut():
    z = np.arange(0.0, 50.0)
    t = np.where(z < 20, 20.0, 20.0 - 0.1 * (z - 20))
    # T(10) = 20, T drops by 0.2 °C at 22 m
    assert float(mixed_layer_depth(z, t)) == pytest.approx(22.0)
    assert float(mixed_layer_depth(z, t, threshold=0.5)) == pytest.approx(25.0)
    assert np.isnan(mixed_layer_depth(z, np.full(z.size, 20.0)))
    both = mixed_layer_depth(z, np.stack([t, np.full(z.size, 20.0)]))
    assert both.shape == (2,) and both[0] == pytest.approx(22.0)
    with pytest.raises(ValueError, match="threshold must be finite and > 0"):
        mixed_layer_depth(z, t, threshold=-1)


def test_thermocline_depth_binned_maximum():
    z = np.arange(0.0, 30.0, 0.1)
    zt, g = thermocline_depth(z, 20 - 5 * np.tanh((z - 12.3) / 2))
    assert float(zt) == pytest.approx(12.0)  # midpoint of bins 11.5 and 12.5
    zr, _ = thermocline_depth(z, 20 - 5 * np.tanh((z - 12.3) / 2), refine=True)
    assert abs(float(zr) - 12.3) < abs(float(zt) - 12.3)
    zs, gs = thermocline_depth(z, 20 - 5 * np.tanh((z - 12.3) / 2), spacing=None)
    assert float(zs) == pytest.approx(12.3, abs=0.06)


def test_initial_guess_and_cubic():
    z = np.arange(0, 60, 0.5)
    g = initial_guess(z, SigmoidProfile(z0=20.0, h=2.0).temperature(z))
    assert g.z_top[0] < 20.0 < g.z_bottom[0]
    coef, _, rmse, n = cubic_max_gradient(z, SigmoidProfile(z0=20.0, h=2.0).temperature(z), 18, 22)
    assert -coef[0, 1] / (2 * coef[0, 0]) == pytest.approx(20.0)
    assert n[0] == 9


# ------------------------------------------------------------- staircases, held peaks
def _steps(z, *steps):
    """Sum of tanh steps (depth, drop, half-width) on 20 °C."""
    return 20.0 - sum(dt / 2 * np.tanh((z - z0) / h) for z0, dt, h in steps)


def test_window_stops_at_the_valley_before_a_neighbouring_step():
    z = np.arange(0.0, 80.0, 0.5)
    noise = np.random.default_rng(5).normal(0.0, 0.005, z.size)
    # a sharp step (0.71 °C/m) at 26 m over a broad one (0.38 °C/m) at 40 m
    t = _steps(z, (40.0, 3.0, 4.0), (26.0, 1.0, 0.7)) + noise
    g = initial_guess(z, t)
    assert g.z_max[0] == pytest.approx(26.0) and np.isneginf(g.step_top[0])
    assert 28.0 <= g.step_bottom[0] <= 31.0  # the valley between the steps
    fit = fit_arrays(z, t, column=False)  # the window of the peak stage
    zm = fit.values[0, fit.names.index("z_max_gradient")]
    assert fit.success[0] and zm == pytest.approx(26.0, abs=0.5)
    # window: one thermocline span plus eight levels above the top, down to the valley
    pad = (g.z_bottom[0] - g.z_top[0]) + 8 * 0.5
    assert fit.n[0] == ((z >= g.z_top[0] - pad) & (z <= g.step_bottom[0])).sum() == 19
    # a robust loss (spikes) keeps the uncut window
    assert fit_arrays(z, t, loss="soft_l1", column=False).n[0] == 27


def test_smooth_noisy_thermoclines_have_no_steps_and_no_held_peaks():
    rng = np.random.default_rng(3)
    z, t, _ = _random_six(500, rng)
    noisy = t + rng.normal(0.0, 0.01, t.shape)
    g = initial_guess(z, noisy)
    assert np.isfinite(g.step_top).mean() < 0.01 and np.isfinite(g.step_bottom).mean() < 0.01
    # the noise of each cast, from all its levels: σ = 0.01 °C
    assert np.median(g.noise) == pytest.approx(0.01, rel=0.15)
    fit = fit_arrays(z, noisy, min_delta_t=0.1)
    assert (fit.status == 6).sum() == 0  # fits to the noise are never held


def test_held_peaks_stay_by_the_binned_maximum():
    # random staircases (3-5 sharp steps 1-3 m apart over a linear deep gradient): about a
    # quarter are held; a held fit (status 6) has its peak within one bin of
    # Guess.z_anchor and an RMSE within 10 % of the free fit's; the others are the free
    # fit unchanged; anchor=None never holds
    z = np.arange(0.0, 90.0, 0.5)
    rng = np.random.default_rng(0)
    casts = []
    for _ in range(60):
        k, z0 = rng.integers(3, 6), rng.uniform(25, 45)
        gaps = rng.uniform(1.0, 3.0, k)
        t = 20 - rng.uniform(0.02, 0.1) * np.clip(z - z0, 0, 30)
        for j in range(k):
            h = rng.uniform(0.05, 0.2)
            t = t - rng.uniform(0.3, 0.8) / 2 * (1 + np.tanh((z - z0 - gaps[: j + 1].sum()) / h))
        casts.append(t + rng.normal(0.0, 0.003, z.size))
    t = np.stack(casts)
    # the six-parameter peaks (peak_models=(): no sigmoid refinement, see
    # test_sigmoid_peak_refinement_*)
    opts = dict(column=False, peak_models=())
    held, free = fit_arrays(z, t, **opts), fit_arrays(z, t, anchor=None, **opts)
    assert not (free.status == 6).any()
    h = held.status == 6
    assert 8 <= h.sum() <= 20, h.sum()
    i = held.names.index("z_max_gradient")
    za = initial_guess(z, t).z_anchor
    assert (np.abs(held.values[h, i] - za[h]) <= 1.0 + 1e-9).all()
    assert (held.rmse[h] <= 1.1 * free.rmse[h] + 1e-12).all()
    assert (np.abs(free.values[h, i] - za[h]) > 1.0).all()  # held only when away
    np.testing.assert_array_equal(held.values[~h], free.values[~h])


def test_a_gradient_that_does_not_peak_is_no_thermocline_peak():
    # T = 20 - 0.002 z²: G = 0.004 z rises all the way down; no fit may call a point of it
    # the maximum gradient (the six-parameter G_max must exceed both layer gradients)
    z = np.arange(0.0, 80.0, 0.5)
    fit = fit_arrays(z, 20.0 - 0.002 * z**2, min_delta_t=0.1)
    assert fit.status[0] == 4 and np.isnan(fit.values[0]).all()
    assert "does not peak there" in status_messages(fit)[0]
    # each model's message gives its own reason (a tanh fit was told of the six-parameter
    # gradient and of the quadratic's)
    msg = status_messages(replace(fit, model="tanh"))[0]
    assert msg == "no maximum gradient inside the thermocline: the fitted peak lies outside " \
        "[z_top, z_bottom]"  # fmt: skip


def test_casts_without_levels_have_too_few_points():
    # a cast with no level in water, alone or in a batch: too few points, never a traceback
    assert fit_arrays(np.zeros((3, 0)), np.zeros((3, 0))).status.tolist() == [1, 1, 1]
    zt, g = thermocline_depth(np.zeros((2, 0)), np.zeros((2, 0)))
    assert zt.shape == (2,) and np.isnan(zt).all() and np.isnan(g).all()
    assert np.isnan(thermocline_depth([1.0], [20.0])[0])
    air = ctdkit.make_profile(depth=[-1.0, -0.5], temperature=[20.0, 20.0], latitude=45.0)
    fit = fit_thermocline(air)
    assert not fit.success and fit.message.startswith("too few points: 0 valid levels")
    z = np.arange(60.0)
    water = ctdkit.make_profile(depth=z, temperature=20 - 5 * np.tanh((z - 20) / 3), latitude=45.0)
    both = fit_thermocline(ctdkit.stack_casts([air, water]))
    assert both.success.tolist() == [False, True]


def test_width_pairs_and_starts():
    from ctdkit.thermocline.solver import width_pairs as _width_pairs

    assert _width_pairs((1.0, 0.5)) == ((1.0, 1.0), (1.0, 0.5), (0.5, 1.0), (0.5, 0.5))
    assert _width_pairs((2.0,)) == ((2.0, 2.0),)
    with pytest.raises(ValueError, match="starts must hold at least one width factor"):
        fit_arrays(np.arange(40.0), np.linspace(20, 10, 40), starts=())


def test_raw_cast_in_air_samples_and_levels_are_kept_as_levels():
    # samples above the surface (in air, on deck) are not fitted; a raw cast whose samples
    # are already levels a bin apart or more (a binned .cnv) is fitted on those levels
    z = np.arange(0.0, 60.0, 1.0) + 0.37
    t = SigmoidProfile(z0=25.0, h=3.0, delta_t=6.0, t0=20.0).temperature(z)
    ds = ctdkit.make_profile(depth=z, temperature=t, latitude=45.0)
    air = ctdkit.make_profile(
        depth=np.r_[-0.3, -0.1, z], temperature=np.r_[35.0, 33.0, t], latitude=45.0
    )
    a, b = fit_thermocline(ds), fit_thermocline(air)
    assert a.success and a.params == b.params
    assert a.n == b.n
    out = fitted_dataset(ds, a)
    np.testing.assert_allclose(out["depth"].values, z)  # not snapped to 0.25 m bin centres


# ------------------------------------------------------------------------ real casts
def _read(shared_data, rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ctdkit.CtdkitWarning)
        return ctdkit.read(shared_data / rel)


# issue 5: the real casts of ../shared/data with a thermocline resolved by their sampling
# (MANIFEST max |dT/dz| of the 1 m bins in the comments); the others are in
# test_real_casts_the_model_does_not_meet and docs/user/50_thermocline.rst
REAL_CASTS = [
    ("ctd/CTD_with_sigma_e00.cnv", "temperature"),  # -0.63 °C/m at 42 m, three steps
    ("ctd/CTD-spiked-unfiltered.cnv.bz2", "temperature"),  # -0.74 °C/m at 60 m, 24 Hz
    ("ctd/small.cnv.bz2", "temperature"),  # -0.54 °C/m at 12 m, sharp onset at 10.5-11 m
    ("ctd/ctd.cnv.gz", "temperature"),  # -1.61 °C/m at 5 m
    ("ctd/BED0302.CNV", "temperature"),  # same cast untrimmed, garbage first scan
    ("ctd/dPIRX010.cnv", "temperature_2"),  # -1.08 °C/m at 70 m, second step at 59-61 m
    ("ctd/SBE19plus.cnv", "temperature"),  # -0.72 °C/m at 6 m, second step at 9-10 m, soak
    ("glider/p5420304.nc", "temperature"),  # down cast 36-39 m, -0.25 °C/m
]


def _reference(ds, variable):
    """The issue's reference: maximum of the 1 m-binned gradient of the down cast."""
    try:
        ds = ctdkit.select_leg(ds, "down")
    except ValueError:
        pass
    return float(thermocline_depth(ds["depth"].values, ds[variable].values, spacing=1.0)[0])


@pytest.mark.parametrize(("rel", "variable"), REAL_CASTS)
def test_real_casts_with_a_thermocline(shared_data, rel, variable):
    ds = _read(shared_data, rel)
    fit = fit_thermocline(ds, variable=variable)
    assert fit.success, fit.message
    p = fit.params
    assert abs(p["z_max_gradient"] - _reference(ds, variable)) <= 1.0
    assert p["z_top"] < p["z_max_gradient"] < p["z_bottom"]
    assert fit.rmse_peak < 0.1
    # the gradient peaks at z_max: max_gradient above both layer gradients (a column fit);
    # without one the layer parameters are not reported and the message says why
    if fit.column:
        assert p["max_gradient"] > max(p["gradient_above"], p["gradient_below"])
    else:
        assert np.isnan(p["surface_temperature"]) and "the column fit failed" in fit.message


def test_real_cast_staircase_window(shared_data):
    # dPIRX010 secondary sensor: the 69 m step (1.08 °C/m) has a neighbour of 0.45 °C/m at
    # 59-62 m.  The window stops at the valley between them (63.5 m), so the linear layer
    # above the peak is not asked to hold the other step: RMSE 0.047 °C on 18 levels,
    # against 0.130 °C over the window of one thermocline span each side (55-82 m).
    ds = _read(shared_data, "ctd/dPIRX010.cnv")
    z, t = ds["depth"].values, ds["temperature_2"].values
    g = initial_guess(z, t)
    assert 63.0 < g.step_top[0] < 64.5 and g.step_bottom[0] > 80.0
    fit = fit_thermocline(ds, variable="temperature_2", column=False)
    assert fit.n == 18 and fit.rmse == pytest.approx(0.047, abs=0.003)
    assert fit.params["z_max_gradient"] == pytest.approx(69.1, abs=0.2)
    wide = fit_thermocline(
        ds, variable="temperature_2", depth_range=(55.4, 81.8), window=None, column=False
    )
    assert wide.rmse == pytest.approx(0.130, abs=0.005)
    # the same peak: the window changes the layers, not the thermocline
    assert wide.params["z_max_gradient"] == pytest.approx(fit.params["z_max_gradient"], abs=0.1)
    # a robust loss means spikes, which cannot be told from fine structure: no cut
    robust = fit_thermocline(ds, variable="temperature_2", loss="soft_l1", column=False)
    assert robust.n == 27


def test_real_cast_held_peak(shared_data):
    # CTD_with_sigma_e00: steps at 35, 38 and 41 m of nearly equal strength (one level
    # each), the 1 m-binned maximum at 41 m.  The free least-squares peak is at 42.6 m
    # with a standard error of 6.9 m: the RMSE hardly depends on where the peak is, and the
    # residuals (0.089 °C) are 9 times the noise of the cast, so the fit is refitted with
    # the peak held within one bin (1 m) of the binned maximum, for 2 % more RMSE.
    ds = _read(shared_data, "ctd/CTD_with_sigma_e00.cnv")
    free = fit_thermocline(ds, anchor=None, column=False)
    assert free.success and free.message == "converged"
    assert free.params["z_max_gradient"] == pytest.approx(42.6, abs=0.2)
    assert free.stderr["z_max_gradient"] > 5.0
    fit = fit_thermocline(ds, column=False)
    assert fit.success and fit.message.startswith("converged with the peak held")
    z_anchor = initial_guess(ds["depth"].values, ds["temperature"].values).z_anchor[0]
    assert z_anchor == pytest.approx(41.0)
    assert abs(fit.params["z_max_gradient"] - z_anchor) <= 1.0
    assert free.rmse < fit.rmse <= 1.1 * free.rmse
    # restarts: the single start stops in a worse minimum
    one = fit_thermocline(ds, starts=(1.0,), anchor=None, column=False)
    assert one.rmse == pytest.approx(0.0998, abs=0.001)
    assert free.rmse == pytest.approx(0.0892, abs=0.001)


def test_real_casts_the_model_does_not_meet(shared_data):
    # Measured and documented (docs/user/50_thermocline.rst), not targets.
    # p5420304 up cast: levels 1.5 m apart; the fitted peak 34.7 m is 1.3 m above the
    # 1 m-binned maximum (36.0 m), within a level spacing, so it is not held
    ds = _read(shared_data, "glider/p5420304.nc")
    up = ctdkit.select_leg(ds, "up")
    fit = fit_thermocline(up, column=False)
    assert fit.success and fit.message == "converged" and fit.rmse < 0.05
    assert fit.params["z_max_gradient"] == pytest.approx(34.7, abs=0.1)
    assert _reference(up, "temperature") == 36.0
    # D4902337 (2 dbar Argo): two steps (20-22 m and 38-44 m) and a near-surface
    # artefact that holds the 1 m-binned maximum (2 m; MANIFEST: "below 5 m -0.57 at
    # 21.5 m"); the window of the upper step (7-33 m, 14 levels) fits it to 0.052 °C
    ds = _read(shared_data, "argo/D4902337_219.nc")
    fit = fit_thermocline(ds, column=False)
    assert fit.success[0] and fit.rmse[0] < 0.06 and fit.n[0] == 14
    assert 20.0 < fit.params["z_max_gradient"][0] < 21.0
    assert _reference(ds.isel(cast=0), "temperature") == 2.0


def test_real_argo_cast_is_too_coarse(shared_data):
    # MANIFEST: D4901079_007, -0.62 °C/m at 24 m but with a 9 m gap: levels at 4, 10, 19, 29,
    # 39 m, so the thermocline holds 4 levels for 7 parameters and the 1 m-binned maximum is
    # itself only known to ±5 m: the 1 m target is below the sampling.  Over the guessed
    # window (17 levels to 130 m, with a warm layer below 60 m) the fit "converges" to a poor
    # profile (RMSE 0.66 °C, a known limit) that max_rmse=0.5 refuses; over the upper 60 m
    # there are too few levels.
    ds = _read(shared_data, "argo/D4901079_007.nc")
    fit = fit_thermocline(ds)
    assert fit.rmse[0] > 0.5
    # ... and is refused rather than reported as a success
    assert not fit.success[0] and fit.message[0].startswith("poor fit: RMSE 0.6")
    assert np.isnan(fit.params["z_max_gradient"][0])
    assert fit_thermocline(ds, max_rmse=None).success[0]
    top = fit_thermocline(ds, depth_range=(0.0, 60.0), window=None)
    assert not top.success[0]
    assert top.message[0].startswith(
        "too few points: 7 valid levels in the fit window, need at least 8"
    )


def test_real_cast_without_thermocline(shared_data):
    # MANIFEST: sta0860 is well mixed (21.9-22.6 °C), the negative control
    fit = fit_thermocline(_read(shared_data, "ctd/sta0860.cnv"))
    assert fit.success is False
    assert fit.message.startswith("no thermocline: temperature drop across the strongest gradient")


# --------------------------------------------------------------------------- CLI
@pytest.mark.parametrize("model", ["six-parameter", "three-layer", "three-parameter", "tanh"])
def test_cli_json_keys(run_cli, model):
    proc = run_cli("fit", "--profile", "asymmetric", "--model", model, "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    keys = JSON_KEYS[model]
    assert tuple(out)[: len(keys)] == keys
    pars = [k for k in keys if k not in ("rmse", "success")]
    assert tuple(out)[len(keys) :] == (*(f"{k}_stderr" for k in pars), *JSON_EXTRA)
    assert out["message"] == "converged" and out["n_levels"] > 0
    assert out["success"] is True


def test_cli_notes_a_held_peak(run_cli, shared_data):
    proc = run_cli("fit", shared_data / "ctd/CTD_with_sigma_e00.cnv", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["success"] is True and abs(out["z_max_gradient"] - 41.0) <= 1.0
    assert "ctdkit fit: note: converged with the peak held" in proc.stderr
    assert "warning" not in proc.stderr


def test_cli_plot_out_and_failure(run_cli, shared_data, tmp_path):
    png, nc = tmp_path / "fit.png", tmp_path / "fit.nc"
    proc = run_cli("fit", "--profile", "tanh", "--model", "tanh", "--plot", png, "--out", nc)
    assert proc.returncode == 0, proc.stderr
    assert png.stat().st_size > 10_000
    with xr.open_dataset(nc) as back:
        assert float(back["z_max_gradient"]) == pytest.approx(15.0)
    proc = run_cli("fit", shared_data / "ctd/sta0860.cnv", "--json")
    assert proc.returncode == 1  # no cast could be fitted
    assert json.loads(proc.stdout)["success"] is False
    assert "no thermocline" in proc.stderr
    assert proc.stderr.splitlines()[-1] == "ctdkit fit: fitted 0 of 1 cast: 1 no thermocline"
    proc = run_cli("fit", "--profile", "tanh", "--model", "nine")
    assert proc.returncode == 2 and "invalid choice" in proc.stderr


def test_plot_function_returns_axes():
    import matplotlib.pyplot as plt

    from ctdkit.plot import plot_thermocline_fit

    ds = datasets.load("asymmetric")
    fit = fit_thermocline(ds)
    _, axes = plt.subplots(1, 3)
    out = plot_thermocline_fit(ds.depth, ds.temperature, fit, axes=axes)
    assert out[0] is axes[0] and out[0].get_ylim()[0] > out[0].get_ylim()[1]
    batch = fit_thermocline(ds.depth.values, np.stack([ds.temperature.values] * 2))
    with pytest.raises(ValueError, match="draws one cast"):
        plot_thermocline_fit(ds.depth, ds.temperature, batch)
    plt.close("all")


def test_plot_gradient_panel_of_a_dense_cast_shows_1m_bins():
    # a 24 Hz-like cast (0.02 m levels, σ = 0.005 °C): first differences are ±0.35 °C/m
    # of noise around the 0.2 °C/m peak (1/5 sech²); the panel draws the 1 m-binned
    # gradient and its scale stays near the peak (the raw differences span ±1.3 °C/m)
    import matplotlib.pyplot as plt

    from ctdkit.plot import plot_thermocline_fit

    rng = np.random.default_rng(3)
    z = np.arange(0.0, 60.0, 0.02)
    t = 20.0 - 1.0 * (1.0 + np.tanh((z - 30.0) / 5.0)) + rng.normal(0.0, 0.005, z.size)
    fit = fit_thermocline(z, t)
    axes = plot_thermocline_fit(z, t, fit)
    lo, hi = axes[1].get_xlim()
    assert 0.2 < hi < 0.25 and -0.05 < lo < 0.0, (lo, hi)
    labels = [ln.get_label() for ln in axes[1].get_lines()]
    assert "data, 1 m bins" in labels
    plt.close("all")


def test_plot_keeps_the_levels_left_out_above_a_cold_surface_layer_in_view():
    # a 4 m soak 1.4 °C colder than the mixed layer: the column starts at 4 m; the axis
    # was cropped 10 % of the column above it (at 0.7 m), hiding the levels the message
    # names; now it starts at the surface and draws them as open circles
    import matplotlib.pyplot as plt

    from ctdkit.plot import plot_thermocline_fit

    z = np.arange(0.0, 40.0, 0.25)
    t = np.where(z < 4, 25.3 + 0.35 * z, 26.7) - 2 * (1 + np.tanh((z - 16) / 2))
    t = t + np.random.default_rng(0).normal(0, 0.005, z.size)
    fit = fit_thermocline(z, t)
    assert fit.column and fit.depth_range[0] == 4.0 and "left out of the column" in fit.message
    ax = plot_thermocline_fit(z, t, fit)
    assert ax[0].get_ylim() == (39.75, 0.0)
    left = [ln for ln in ax[0].get_lines() if ln.get_marker() == "o"]
    assert len(left) == 1 and left[0].get_ydata().max() < 4.0 and left[0].get_ydata().size == 16
    assert "left out of the column" in [t.get_text() for t in ax[1].get_legend().get_texts()]
    plt.close("all")


# ------------------------------------------------------------ starts, restarts, blocks
def test_noise_estimate_and_adaptive_restart(shared_data):
    from ctdkit.thermocline.rows import noise_level as _noise

    rng = np.random.default_rng(7)
    z = np.arange(0.0, 80.0, 0.5)
    pub = six_pub(z_top=20.0, z_max_gradient=30.0, z_bottom=45.0)
    t = SIX.temperature(np.broadcast_to(z, (20, z.size)), **SIX._kw(np.repeat(pub, 20, 0)))
    t = t + rng.normal(0.0, 0.01, t.shape)
    # 1.4826·median|Δ²T|/√6 recovers σ = 0.01 °C despite the thermocline
    assert np.median(_noise(t, np.ones_like(t))) == pytest.approx(0.01, rel=0.1)
    # smooth casts that fit to their noise get one start: same result as starts=(1.0,)
    one, auto = fit_arrays(z, t, starts=(1.0,), column=False), fit_arrays(z, t, column=False)
    np.testing.assert_array_equal(one.n_iter, auto.n_iter)
    np.testing.assert_array_equal(one.values, auto.values)
    # a cast whose first fit leaves residuals >> noise gets the further starts (pairs
    # of width factors): p5420304 (MANIFEST: down cast 36-39 m) drops from 0.029 to
    # 0.023 °C and its peak moves from 37.4 to 39.3 m
    # (prepare=False: the pinned figures are of every sample, as before ctdkit.prepare)
    ds = _read(shared_data, "glider/p5420304.nc")
    one = fit_thermocline(ds, starts=(1.0,), column=False, prepare=False)
    auto = fit_thermocline(ds, column=False, prepare=False)
    every = fit_thermocline(ds, restart=None, column=False, prepare=False)
    assert one.rmse == pytest.approx(0.0294, abs=0.001)
    assert auto.rmse == pytest.approx(0.0234, abs=0.001)
    assert auto.params["z_max_gradient"] == pytest.approx(39.3, abs=0.1)
    assert auto.rmse == every.rmse


def test_restart_policy_keeps_smooth_casts_of_another_shape_and_rescues_bad_first_fits(tanh_casts):
    from ctdkit.thermocline.solver import SHAPE, restart_cases

    # tanh casts: the six-parameter fit misses the sech² gradient by 1.2-1.8 % of the drop
    # (3-9 noise levels), yet 25 starts find the same optimum: most keep one start
    # (measured 57 of 60), and the peaks are those of every start to 1e-3 m but on one cast
    # (1.0 m apart; 25 starts lower its RMSE by 5 %, 0.063 -> 0.060 °C)
    z, t = tanh_casts(60, 3)
    opts = dict(anchor=None, column=False, peak_models=())  # the six-parameter peaks
    one = fit_arrays(z, t, starts=(1.0,), **opts)
    auto = fit_arrays(z, t, **opts)
    every = fit_arrays(z, t, restart=None, **opts)
    assert np.mean(auto.n_iter == one.n_iter) >= 0.9
    i = auto.names.index("z_max_gradient")
    assert (np.abs(auto.values[:, i] - every.values[:, i]) > 1e-3).sum() <= 1
    # without the shape's misfit (SHAPE = 0: the noise test alone) nearly every cast restarts
    g = initial_guess(z, t)
    rss = (one.rmse**2) * z.size
    theta = SIX.from_public(one.values[:, : len(SIX.params)])
    w = np.ones_like(t)
    zlo, zhi = np.zeros(60), np.full(60, 199.0)
    cases = restart_cases(SIX, g, t, w, rss, theta, zlo, zhi, 2.0)
    assert cases.sum() == (auto.n_iter != one.n_iter).sum() <= 0.2 * 60
    assert (~(rss / z.size <= (2.0 * g.noise) ** 2)).mean() > 0.9
    assert SHAPE == 0.015
    # a cast whose cheap path is wrong is rescued: a six-parameter cast (seeded, σ = 0.01 °C)
    # whose first start stops at 19.5 m, 2.1 m below the true peak, with 3.4 noise levels of
    # RMSE (within the noise plus the shape's misfit) but 1.5 m from the binned maximum: it
    # gets every start, fits to its noise and is not held
    rng = np.random.default_rng(3)
    zz, tt, pub = _random_six(500, rng)
    noisy = (tt + rng.normal(0.0, 0.01, tt.shape))[:1]
    zz = zz[:1] if np.ndim(zz) == 2 else zz
    first = fit_arrays(zz, noisy, starts=(1.0,), anchor=None, column=False, min_delta_t=0.1)
    fit = fit_arrays(zz, noisy, column=False, min_delta_t=0.1)
    assert first.values[0, i] == pytest.approx(19.5, abs=0.05)
    assert first.rmse[0] > 2.0 * initial_guess(zz, noisy).noise[0]
    assert fit.status[0] == 0 and fit.values[0, i] == pytest.approx(pub[0, 5], abs=0.05)
    assert fit.rmse[0] < 0.011


def test_column_stage_restarts_allow_the_shape_misfit(monkeypatch, tanh_casts):
    import ctdkit.thermocline.batch as batch

    # tanh casts: the column fit (peak held in the peak fit's thermocline) misses the sech²
    # shape by more than twice the noise on every cast, so under the noise rule alone
    # (COLUMN_SHAPE None) every column runs its five width pairs (57 column iterations per
    # cast); with the shape's misfit allowed (SHAPE) one start (16), the same optimum
    # (every parameter within 1e-4, measured 7e-5 m)
    z, t = tanh_casts(60, 4)
    peak = fit_arrays(z, t, column=False).n_iter
    shape = fit_arrays(z, t)
    monkeypatch.setattr(batch, "COLUMN_SHAPE", None)
    noise = fit_arrays(z, t)
    assert np.mean(shape.n_iter - peak) < 0.4 * np.mean(noise.n_iter - peak)
    assert (shape.column_status == 0).all() and (noise.column_status == 0).all()
    np.testing.assert_allclose(shape.values, noise.values, atol=1e-4)


def test_blocks_and_threads_do_not_change_the_result():
    rng = np.random.default_rng(11)
    z = np.arange(0.0, 100.0, 1.0)
    n = 1200
    pub = np.repeat(six_pub(), n, 0)
    pub[:, 5] = rng.uniform(25.0, 60.0, n)
    pub[:, 4], pub[:, 6] = pub[:, 5] - 8.0, pub[:, 5] + 12.0
    t = SIX.temperature(np.broadcast_to(z, (n, z.size)), **SIX._kw(pub))
    t = t + rng.normal(0.0, 0.01, t.shape)
    ref = fit_arrays(z, t, workers=1, chunk_size=n)
    for kw in ({}, {"workers": 2, "chunk_size": 7}, {"workers": 1, "chunk_size": 500}):
        got = fit_arrays(z, t, **kw)
        np.testing.assert_allclose(got.values, ref.values, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(got.status, ref.status)


def test_sigmoid_peak_refinement_takes_the_shape_of_the_cast():
    # tanh and logistic thermoclines (one family) between linear layers, σ = 0.01 °C: the
    # six-parameter peak is biased by its parabolic gradient arcs (measured 3 of 40 more
    # than 0.25 m from the true maximum gradient, median 0.12 m); the tanh window fit is
    # clearly better supported (AIC) and gives the peak on every cast, within 0.1 m
    # (measured 0.03 m);
    # the other parameters are the six-parameter stages' (unchanged)
    rng = np.random.default_rng(7)
    n, z = 40, np.arange(200.0)
    kind = np.where(np.arange(n) % 2 == 0, "tanh", "logistic")
    t, true = np.empty((n, z.size)), np.empty(n)
    fine = np.arange(0.0, 200.0, 0.001)
    for i in range(n):
        prof = SigmoidProfile(
            kind=kind[i],
            z0=rng.uniform(20, 150),
            h=rng.uniform(1.0, 8.0),
            t0=20.0,
            delta_t=rng.uniform(2, 8),
            g_mixed=rng.uniform(0, 0.01),
            g_deep=rng.uniform(0, 0.03),
        )
        t[i] = prof.temperature(z) + rng.normal(0.0, 0.01, z.size)
        true[i] = fine[np.argmax(prof.gradient(fine))]
    fit, six = fit_arrays(z, t), fit_arrays(z, t, peak_models=())
    i = fit.names.index("z_max_gradient")
    assert (fit.peak_model == "tanh").all() and (six.peak_model == "six-parameter").all()
    assert np.abs(fit.values[:, i] - true).max() < 0.1
    assert (np.abs(six.values[:, i] - true) > 0.25).sum() >= 2
    other = [j for j, k in enumerate(fit.names) if k not in ("z_max_gradient", "max_gradient")]
    np.testing.assert_allclose(fit.values[:, other], six.values[:, other], atol=0.05)
    # the sigmoid's RMSE is the noise; the six-parameter's 2-9 noise levels
    assert np.median(fit.rmse_peak) < 0.012 < np.median(six.rmse_peak)
    # the API and the JSON say which model gave the peak
    one = fit_thermocline(z, t[0])
    assert one.peak_model == "tanh" and one.summary()["peak_model"] == "tanh"
    with pytest.raises(ValueError, match="peak_models must be one of"):
        fit_arrays(z, t[:1], peak_models=("cubic",))


def test_sigmoid_peak_refinement_keeps_the_six_parameter_peak_of_its_own_casts():
    # casts of the six-parameter model itself (σ = 0.01 °C): no sigmoid is better
    # supported, the peaks are the six-parameter fit's bit for bit
    rng = np.random.default_rng(5)
    z, t, _ = _random_six(200, rng)
    noisy = t + rng.normal(0.0, 0.01, t.shape)
    fit, six = fit_arrays(z, noisy), fit_arrays(z, noisy, peak_models=())
    ok = fit.success
    assert ok.mean() > 0.9 and (fit.peak_model[ok] == "six-parameter").mean() >= 0.99
    same = fit.peak_model == "six-parameter"
    np.testing.assert_array_equal(fit.values[same], six.values[same])


@settings(max_examples=30, deadline=None)
@given(
    st.sampled_from(["tanh", "logistic"]),
    st.floats(0.3, 10.0),
    st.floats(0.5, 8.0),
    st.floats(0.0, 0.05),
    st.floats(0.0, 0.05),
)
def test_sigmoid_maximum_gradient_matches_a_fine_grid(kind, h, dt, gm, gd):
    # the two-level grid (0.1 h, then 0.01 h) of SigmoidModel.derived finds the maximum of
    # G that a 0.0005 h grid over z0 ± 3 h finds, to 1e-3 h (the vertex of a parabola
    # through points 0.01 h apart, as the 601-point grid it replaces; measured 2e-4 h)
    mdl = MODELS[kind]
    pub = np.array([[20.0, gm, gd, dt, 50.0, h]])
    der = mdl.derived(pub)
    u = np.arange(-3.0, 3.0, 0.0005)
    g = mdl.gradient(50.0 + h * u[None, :], **mdl._kw(pub))[0]
    assume(0 < np.argmax(g) < u.size - 1)  # a maximum inside z0 ± 3 h
    assert der[0, 2] == pytest.approx(50.0 + h * u[np.argmax(g)], abs=1e-3 * h)
    assert der[0, 3] == pytest.approx(g.max(), rel=1e-6)


def test_cli_plot_title_names_the_file_and_the_cast():
    import argparse

    import xarray as xr

    from ctdkit.cli.fit import _title

    ds = xr.Dataset({"time": ((), np.datetime64("2009-08-10T10:00"))})
    args = argparse.Namespace(file="/data/lake/Sparkling.daily.wtr", cast=100, profile=None)
    assert _title(args, ds) == "Sparkling.daily.wtr, cast 100 (2009-08-10 10:00)"
    args = argparse.Namespace(file=None, cast=None, profile="tanh")
    assert _title(args, xr.Dataset()) == "tanh"


@pytest.mark.parametrize(("flag", "expected"), [((), True), (("--no-prepare",), False)])
def test_cli_no_prepare_reaches_fit_thermocline(monkeypatch, capsys, flag, expected):
    import ctdkit.cli.fit as cli_fit
    from ctdkit.cli import main

    seen = {}

    def spy(ds, **kw):
        seen.update(kw)
        return fit_thermocline(ds, **kw)

    monkeypatch.setattr(cli_fit, "fit_thermocline", spy)
    assert main(["fit", "--profile", "tanh", "--json", *flag]) == 0
    assert seen["prepare"] is expected
    assert json.loads(capsys.readouterr().out)["success"] is True


def test_lazy_kernel_first_calls_from_threads_make_one_dispatcher(monkeypatch):
    # fit_arrays runs two threads; their first calls of a kernel must share one
    # dispatcher (a slow fake numba makes the race certain without the lock)
    import time
    import types
    from concurrent.futures import ThreadPoolExecutor

    import ctdkit._numba as nb

    made = []

    def njit(**_):
        def wrap(f):
            time.sleep(0.05)
            made.append(f)
            return f

        return wrap

    monkeypatch.setattr(nb, "import_numba", lambda: types.SimpleNamespace(njit=njit))
    kernel = nb.LazyKernel(lambda a, b: a + b)
    with ThreadPoolExecutor(4) as ex:
        out = list(ex.map(lambda i: kernel(i, 1.0), range(8)))
    assert out == [i + 1.0 for i in range(8)]
    assert len(made) == 1
