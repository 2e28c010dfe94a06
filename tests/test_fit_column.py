"""Issue 13: the whole-column fit, every sampling, a reference for the fitter, the CLI summary.

The 1 m-binned reference of the real casts is computed here with plain numpy
(:func:`reference`), not by the code under test.
"""

from __future__ import annotations

import json
import sys
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit import fit_thermocline
from ctdkit.analytic import SigmoidProfile
from ctdkit.thermocline import MODELS, cubic_max_gradient, fit_arrays, initial_guess
from ctdkit.thermocline.batch import COLD_SURFACE, cold_surface
from ctdkit.thermocline.models import SigmoidModel

SIX = MODELS["six-parameter"]


def reference(z, t, frac=0.1):
    """1 m bins [k, k+1); G between consecutive bins; peak; run above frac·peak; mixed-layer T."""
    z, t = np.ravel(np.asarray(z, float)), np.ravel(np.asarray(t, float))
    ok = np.isfinite(z) & np.isfinite(t) & (z >= 0)
    z, t = z[ok], t[ok]
    k = np.floor(z).astype(int)
    ks = np.unique(k)
    tb = np.array([t[k == j].mean() for j in ks])
    zb = ks + 0.5
    g = -np.diff(tb) / np.diff(zb)
    zm = 0.5 * (zb[1:] + zb[:-1])
    p = int(np.argmax(g))
    i = j = p
    while i > 0 and g[i - 1] > frac * g[p]:
        i -= 1
    while j < g.size - 1 and g[j + 1] > frac * g[p]:
        j += 1
    return {"peak": zm[p], "top": zm[i], "bottom": zm[j], "t_mixed": tb[zb <= zm[i]].mean()}


def _read(shared_data, rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ctdkit.read(shared_data / rel)


def _down(ds):
    try:
        return ctdkit.select_leg(ds, "down")
    except ValueError:
        return ds


# ---------------------------------------------------------------- 1. the whole column
def test_column_fit_of_a_thermocline_between_linear_layers():
    # tanh step between an isothermal mixed layer and a linear deep layer (not the model)
    z = np.arange(0.0, 80.0, 0.5)
    t = SigmoidProfile(z0=20.0, h=2.0, t0=20.0, g_mixed=0.0, g_deep=0.02, delta_t=5.0)
    rng = np.random.default_rng(1)
    fit = fit_thermocline(z, t.temperature(z) + rng.normal(0, 0.01, z.size))
    p = fit.params
    assert fit.success and fit.column and fit.message == "converged"
    assert p["surface_temperature"] == pytest.approx(20.0, abs=0.05)
    assert abs(p["gradient_above"]) < 0.01 and p["gradient_below"] == pytest.approx(0.02, abs=0.01)
    assert p["z_max_gradient"] == pytest.approx(20.0, abs=0.1)
    # the column reaches z_bottom + (z_bottom - z_top), and the model describes it
    lo, hi = fit.depth_range
    assert lo == 0.0 and hi >= p["z_bottom"] + (p["z_bottom"] - p["z_top"])
    # rmse_column compares 1 m bin means with the model at their mean depth: the curvature
    # of T inside a bin of the 2 m-thick step adds a few hundredths
    assert fit.rmse_column < 0.1 and fit.rmse < 0.05
    # the drawn model peaks where the reported peak is (held in the peak fit's thermocline;
    # on a smooth cast the column's free optimum is there)
    assert fit.model_params["z_max_gradient"] == pytest.approx(p["z_max_gradient"], abs=0.05)
    # column=False: the one-stage window fit, whose layers are local
    win = fit_thermocline(z, t.temperature(z), column=False)
    assert win.depth_range[0] > 0.0 and not win.column


def test_a_column_fit_covers_the_range_it_describes():
    # a broad metalimnion (8 °C over ~40 m) with a sharp 1.5 °C step at 62 m, an
    # isothermal mixed layer and a curved deep layer.  The peak fit's thermocline is the
    # step's (~1.5 m), so the first column reaches 73 m only, while the column fit's
    # layers end at ~46 and ~69 m: its described range (to z_bottom + (z_bottom - z_top),
    # ~92 m) would be an extrapolation (measured rmse_column 0.65 °C, gradient_below
    # 0.15 °C/m).  Extended and refitted it covers it: measured rmse_column 0.18 °C,
    # z_top 44.1 m, z_bottom 73.6 m (the 10 % edges of the tanh: 38 / 84 m)
    z = np.arange(0.0, 250.0, 0.5)
    rng = np.random.default_rng(3)
    t = 26 - 4 * (1 + np.tanh((z - 60) / 12)) - 0.75 * (1 + np.tanh((z - 62) / 0.6))
    t = t - 2 * (1 - np.exp(-np.maximum(z - 100, 0) / 60)) + rng.normal(0, 0.005, z.size)
    fit = fit_thermocline(z, t)
    p = fit.params
    assert fit.success and fit.column, fit.message
    lo, hi = fit.depth_range
    assert hi >= p["z_bottom"] + (p["z_bottom"] - p["z_top"])
    assert fit.rmse_column < 0.25
    assert p["surface_temperature"] == pytest.approx(26.0, abs=0.2)
    assert abs(p["gradient_above"]) < 0.02 and abs(p["gradient_below"]) < 0.05
    assert 38.0 < p["z_top"] < 48.0 and 70.0 < p["z_bottom"] < 84.0
    # the peak is the step's (peak stage); the drawn model peaks inside the thermocline
    assert p["z_max_gradient"] == pytest.approx(62.0, abs=1.0)
    assert p["z_top"] < fit.model_params["z_max_gradient"] < p["z_bottom"]


def test_a_deep_layer_that_is_still_thermocline_extends_the_column():
    # a sharp 2 °C step at 5 m over a diffuse 5 °C thermocline centred at 9 m (h = 3 m)
    # and a 0.05 °C/m deep layer (as ctd/ctd.cnv.gz): the peak fit's thermocline is the
    # step's, so the first column ends at 15 m and its "deep layer" is the diffuse
    # thermocline (measured gradient_below 0.22 °C/m, above 10 % of the peak).  Extended
    # (to 49.5 m) and refitted: gradient_below 0.053, z_bottom 14.9 m, rmse_column 0.14 °C
    z = np.arange(0.0, 60.0, 0.25)
    rng = np.random.default_rng(4)
    t = 15 - (1 + np.tanh((z - 5) / 0.4)) - 2.5 * (1 + np.tanh((z - 9) / 3.0))
    t = t - 0.05 * np.maximum(z - 5, 0) + rng.normal(0, 0.005, z.size)
    fit = fit_thermocline(z, t)
    p = fit.params
    assert fit.success and fit.column, fit.message
    assert p["gradient_below"] == pytest.approx(0.05, abs=0.02)
    assert abs(p["gradient_above"]) < 0.06  # the diffuse tanh reaches the surface
    assert p["z_bottom"] > 13.0 and fit.depth_range[1] > 40.0
    assert fit.rmse_column < 0.2
    assert p["z_max_gradient"] == pytest.approx(5.0, abs=0.5)


def test_a_layer_beyond_the_levels_is_not_reported():
    # the cast ends at 21.75 m, inside a tanh thermocline centred at 20 m (h = 2 m): the
    # column fit's bottom (measured 21.8 m) lies below the deepest level, so its deep
    # layer holds no level and gradient_below is the arc's extrapolation (NaN); the mixed
    # layer and the peak are measured, and the drawn model keeps its gradient_below
    z = np.arange(0.0, 22.0, 0.25)
    t = SigmoidProfile(z0=20.0, h=2.0, t0=20.0, g_mixed=0.0, g_deep=0.02, delta_t=5.0)
    rng = np.random.default_rng(2)
    fit = fit_thermocline(z, t.temperature(z) + rng.normal(0, 0.01, z.size))
    p = fit.params
    assert fit.success and fit.column
    assert p["z_bottom"] > z[-1] and np.isnan(p["gradient_below"])
    assert np.isnan(fit.stderr["gradient_below"])
    assert np.isfinite(fit.model_params["gradient_below"])
    assert p["surface_temperature"] == pytest.approx(20.0, abs=0.05)
    assert abs(p["gradient_above"]) < 0.01
    assert (
        "gradient_below not reported (fewer than 2 levels of the column in that layer"
        in fit.message
    )
    # a whole cast of the same thermocline reports it (the test above: 0.02 °C/m)
    z = np.arange(0.0, 80.0, 0.25)
    whole = fit_thermocline(z, t.temperature(z))
    assert whole.params["gradient_below"] == pytest.approx(0.02, abs=0.01)


def test_levels_that_coarsen_with_depth_guess_on_the_fine_levels():
    # an Argo-like profile: 1 m levels to 10 m, 10 m to 200 m, 25 m below (median spacing
    # 25 m, as D2902269_009.nc), a 4 °C tanh thermocline at 30 m over a second, broad one
    # at 150 m.  On a 25 m guess grid the two thermoclines merged (measured: "poor fit",
    # RMSE 0.56 °C); on the finer quarter's 10 m grid the peak is at 30.4 m, RMSE 0.004 °C
    z = np.arange(4.0, 10.0), np.arange(10.0, 200.0, 10.0), np.arange(200.0, 2e3, 25.0)
    z = np.concatenate(z)
    rng = np.random.default_rng(5)
    t = 29 - 2 * (1 + np.tanh((z - 30) / 5)) - 3 * (1 + np.tanh((z - 150) / 40))
    t = t - 6 * (1 - np.exp(-np.maximum(z - 200, 0) / 600)) + rng.normal(0, 0.005, z.size)
    assert float(initial_guess(z, t).spacing[0]) == pytest.approx(10.0)
    fit = fit_thermocline(z, t)
    assert fit.success and fit.column, fit.message
    assert fit.params["z_max_gradient"] == pytest.approx(30.0, abs=1.0)
    assert fit.rmse_peak < 0.01 and fit.rmse_column < 0.05
    assert fit.params["surface_temperature"] == pytest.approx(29.0, abs=0.05)
    # a regular grid keeps its spacing
    zr = np.arange(0.0, 200.0, 2.0)
    assert float(initial_guess(zr, np.interp(zr, z, t)).spacing[0]) == pytest.approx(2.0)


def test_a_cold_surface_layer_is_left_out_of_the_column():
    # a down cast whose first 0.75 m are 1.4 °C colder than the mixed layer (a soak, a
    # sensor still equilibrating: SBE19plus.cnv) over a 3.8 °C tanh thermocline at 8 m.
    # Fitted from the surface the mixed layer bent up to the cold levels (measured:
    # surface_temperature 26.24 °C, gradient_above -0.12 °C/m for a 26.7 °C layer); from
    # the first level at the mixed layer's temperature: 26.77 °C, 0.04 °C/m
    z = np.arange(0.0, 40.0, 0.25)
    rng = np.random.default_rng(6)
    t = 26.7 - 1.9 * (1 + np.tanh((z - 8.0) / 1.5)) - 0.01 * z
    t = t - 1.4 * np.clip(1 - z / 0.75, 0, 1) + rng.normal(0, 0.01, z.size)
    fit = fit_thermocline(z, t)
    p = fit.params
    assert fit.success and fit.column, fit.message
    assert fit.depth_range[0] == 0.75
    assert "levels above 0.75 m are left out of the column (a cold surface layer, 1.39" in (
        fit.message
    )
    assert p["surface_temperature"] == pytest.approx(26.7, abs=0.1)
    assert abs(p["gradient_above"]) < 0.05 and p["z_max_gradient"] == pytest.approx(8.0, abs=0.1)
    # a layer warming with depth all the way to the thermocline (an Arctic cast) has no
    # mixed layer to start at: fitted from the surface, no note
    t2 = 0.1 * z - 3 * (1 + np.tanh((z - 20) / 2)) + rng.normal(0, 0.01, z.size)
    fit = fit_thermocline(z, t2)
    assert fit.success and fit.column and fit.depth_range[0] == 0.0
    assert fit.message == "converged"
    # noise is not a cold layer: the shallowest level 0.1 °C below a layer of σ = 0.03 °C
    t3 = 20 - 3 * (1 + np.tanh((z - 15) / 2)) + rng.normal(0, 0.03, z.size)
    t3[0] -= 0.1
    assert fit_thermocline(z, t3).depth_range[0] == 0.0


@settings(max_examples=40, deadline=None)
@given(
    drops=st.lists(st.floats(0.0, 2.0), min_size=6, max_size=60),
    cold=st.floats(0.0, 3.0),
    n_cold=st.integers(1, 4),
)
def test_cold_surface_properties(drops, cold, n_cold):
    # a cast whose temperature never rises with depth has no cold surface layer; the same
    # cast with its first levels `cold` °C colder starts below them when cold > 0.2 °C
    # and their replacement is shallower than half the layer (no noise: tolerance 0.05)
    z = np.arange(len(drops), dtype=float)[None, :]
    t = 20.0 - np.cumsum(drops)[None, :]
    w, lo, top, noise = np.ones_like(z), np.zeros(1), np.full(1, z[0, -1] + 1), np.zeros(1)
    start, deficit = cold_surface(z, t, w, lo, top, noise)
    assert start[0] == 0.0 and np.isnan(deficit[0])
    assume(abs(cold - COLD_SURFACE) > 1e-6)
    t2 = t.copy()
    t2[0, :n_cold] = t[0, n_cold] - cold  # the first levels colder than the one below
    start, deficit = cold_surface(z, t2, w, lo, top, noise)
    if cold > COLD_SURFACE and n_cold < 0.5 * top[0]:
        assert start[0] == n_cold and deficit[0] == pytest.approx(cold)
    else:
        assert start[0] == 0.0 and np.isnan(deficit[0])


# the casts of the tuning set (docs/user/bench_real_casts.txt) that meet all four targets
COLUMN_CASTS = [
    ("ctd/CTD-spiked-unfiltered.cnv.bz2", "temperature"),
    ("ctd/small.cnv.bz2", "temperature"),
    ("glider/p5420304.nc", "temperature"),
    ("ctd/ctd.cnv.gz", "temperature"),
    ("ctd/BED0302.CNV", "temperature"),
    ("ctd/SBE19plus.cnv", "temperature"),  # below its cold surface layer (0-1.1 m)
]


@pytest.mark.parametrize(("rel", "variable"), COLUMN_CASTS)
def test_real_casts_column_targets(shared_data, rel, variable):
    ds = _read(shared_data, rel)
    fit = fit_thermocline(ds, variable=variable)
    d = _down(ds)
    ref = reference(d["depth"].values, d[variable].values)
    p = fit.params
    assert fit.success and fit.column
    assert abs(p["surface_temperature"] - ref["t_mixed"]) <= 0.5
    assert abs(p["z_top"] - ref["top"]) <= 3.0 and abs(p["z_bottom"] - ref["bottom"]) <= 6.0
    assert fit.rmse_column <= 0.4
    assert abs(p["z_max_gradient"] - ref["peak"]) <= 1.0


def test_real_lake_days_column_targets(shared_data):
    # Sparkling Lake, 200 days of a 20-level chain: the share of the fitted days that meet
    # all four column targets (measured 132 of 170; the others are mostly curved
    # hypolimnia that the linear deep layer cannot follow)
    lake = _read(shared_data, "lake/Sparkling.daily.wtr")
    days = range(0, 200, 4)
    fit = fit_thermocline(lake.isel(cast=list(days)))
    good = 0
    for i, day in enumerate(days):
        if not (fit.success[i] and fit.column[i]):
            continue
        ref = reference(lake["depth"].values, lake["temperature"].values[day])
        p = {k: v[i] for k, v in fit.params.items()}
        good += bool(
            abs(p["surface_temperature"] - ref["t_mixed"]) <= 0.5
            and abs(p["z_top"] - ref["top"]) <= 3.0
            and abs(p["z_bottom"] - ref["bottom"]) <= 6.0
            and fit.rmse_column[i] <= 0.4
        )
    assert fit.success.sum() >= 40 and good >= 0.7 * fit.column.sum(), (good, fit.column.sum())


def test_a_failed_column_reports_no_layer_parameters():
    # a cold surface layer over a warm one (T rises by 4 °C at 8 m) above the thermocline:
    # no six-parameter profile (linear mixed layer) describes that column (RMSE > 0.5 °C)
    z = np.arange(0.0, 120.0, 0.5)
    t = 20 + 2 * (1 + np.tanh((z - 8) / 1.0)) - 6 * (1 + np.tanh((z - 20) / 1.5))
    fit = fit_thermocline(z, t)
    assert fit.success and not fit.column
    assert np.isnan(fit.params["surface_temperature"]) and np.isnan(fit.params["gradient_above"])
    assert fit.params["z_top"] < fit.params["z_max_gradient"] < fit.params["z_bottom"]
    assert fit.params["z_max_gradient"] == pytest.approx(20.0, abs=0.1)
    assert "the column fit failed (poor fit" in fit.message


def test_a_sharp_step_inside_a_wide_metalimnion(shared_data):
    # dPIRX010 (secondary sensor): a 1.2 °C/m step at 69 m inside a metalimnion of
    # 0.2-0.4 °C/m from 40 to 95 m.  With the column's peak held at the step (0.05 m)
    # no profile fitted it (RMSE > 0.5 °C: no layer parameters); held inside the peak
    # fit's thermocline the column is fitted (measured rmse_column 0.47 °C, z_top 52 m,
    # z_bottom 72 m: wider than the step's 65-70 m, narrower than the metalimnion, so
    # the column targets are still missed) and the reported peak stays the step's
    ds = _read(shared_data, "ctd/dPIRX010.cnv")
    fit = fit_thermocline(ds, variable="temperature_2")
    d = _down(ds)
    ref = reference(d["depth"].values, d["temperature_2"].values)
    p = fit.params
    assert fit.success and fit.column, fit.message
    assert abs(p["z_max_gradient"] - ref["peak"]) <= 1.0
    assert p["z_top"] < 60.0 and p["z_bottom"] > 71.0
    assert fit.rmse_column <= 0.5
    assert abs(p["surface_temperature"] - ref["t_mixed"]) < 2.0  # measured 1.8: a warm skin
    # its extension to the described range (to 92 m) does not fit (RMSE > 0.5 °C): the
    # shorter column (to 79.5 m) is kept
    assert fit.depth_range[1] > 75.0


# -------------------------------------------------------------------- 2. every sampling
def test_a_ten_level_chain_is_fitted_and_seven_levels_are_refused():
    z = np.array([0.0, 2, 4, 6, 8, 10, 12, 14, 16, 18])
    t = SigmoidProfile(z0=8.0, h=1.5, t0=22.0, delta_t=10.0).temperature(z)
    fit = fit_thermocline(z, t)
    assert fit.success, fit.message
    assert fit.params["z_max_gradient"] == pytest.approx(8.0, abs=1.0)
    # 7 levels for 7 parameters: exactly determined, refused whatever min_points says
    for mp in (None, 3):
        few = fit_thermocline(z[:7], t[:7], min_points=mp)
        assert not few.success
        assert few.message.startswith("too few points: 7 valid levels in the fit window, need")
        assert "exactly determined" in few.message


def test_three_parameter_refuses_exactly_determined_and_degenerate_windows():
    z = np.arange(0.0, 30.5, 0.5)
    t = 20 - 5 * np.tanh((z - 15.0) / 3.0)
    # four levels between top and bottom: a cubic through them is no fit
    coef, _, rmse, n = cubic_max_gradient(z, t, 14.0, 15.5)
    assert n[0] == 4 and np.isnan(coef).all() and np.isnan(rmse).all()
    # repeated depths do not determine a cubic: NaN for that cast, no LinAlgError
    zz = np.stack([z, np.repeat(z[::4], 4)[: z.size]])
    tt = np.stack([t, np.interp(zz[1], z, t)])
    coef, _, _, n = cubic_max_gradient(zz, tt, 10.0, 12.0)
    assert n.tolist() == [5, 8] and np.isfinite(coef[0]).all() and np.isnan(coef[1]).all()
    batch = fit_thermocline(zz, tt, model="three-parameter")
    assert batch.n.shape == (2,)  # the batch went through


def test_a_degenerate_cast_never_stops_a_three_parameter_batch():
    z = np.arange(0.0, 40.0, 1.0)
    good = 20 - 5 * np.tanh((z - 15.0) / 3.0)
    degenerate = np.where(np.abs(z - 15.0) <= 6, 20.0, np.nan)  # constant inside its window
    fit = fit_thermocline(z, np.stack([good, degenerate, good]), model="three-parameter")
    assert fit.success.tolist() == [True, False, True]


def test_a_whole_argo_file_with_per_profile_bins(shared_data):
    # argopydata_3902131_Sprof: some profiles have levels < 0.25 m apart (binned), the others
    # keep their levels; the stack used to fail with MergeError on depth_bounds
    ds = _read(shared_data, "zoo/argo/argopydata_3902131_Sprof.nc").isel(cast=slice(0, 12))
    fit = fit_thermocline(ds)
    assert fit.is_batch and fit.rmse.shape == (12,) and fit.success.all()
    alone = fit_thermocline(ds.isel(cast=5))
    # the stack holds the other profiles' levels as NaN: the same optimum to the tolerance
    # of the iteration (measured 1e-4 m)
    assert fit.params["z_max_gradient"][5] == pytest.approx(
        alone.params["z_max_gradient"], abs=1e-3
    )


# ------------------------------------------------------------ 4. a reference for the fitter
@pytest.mark.parametrize("name", ["six-parameter", "tanh"])
def test_batched_lm_matches_scipy_least_squares(name):
    # same casts, same start, same bounds: the same optimum as scipy's trust-region
    # reflective least squares, to the tolerance the two stopping rules leave
    from scipy.optimize import least_squares

    mdl = MODELS[name]
    rng = np.random.default_rng(4)
    z = np.arange(0.0, 60.0, 0.5)
    casts = np.stack(
        [
            SigmoidProfile(z0=c, h=h, t0=20.0, g_mixed=0.005, g_deep=0.03).temperature(z)
            + rng.normal(0, 0.02, z.size)
            for c, h in ((18.0, 1.5), (25.0, 3.0), (31.0, 2.0))
        ]
    )
    # peak_models=(): the six-parameter fit's own peak (not a sigmoid's refinement)
    opts = dict(window=None, column=False, anchor=None, starts=(1.0,), max_rmse=None)
    fit = fit_arrays(z, casts, name, ftol=1e-12, xtol=1e-12, peak_models=(), **opts)
    g = initial_guess(z, casts)
    theta0 = mdl.guess(g)
    zlo, zhi = np.zeros(3), np.full(3, z[-1])
    lo, hi = mdl.bounds(zlo, zhi, g.spacing)
    p = len(mdl.params)
    for i in range(3):

        def res(th, i=i):
            return mdl.evaluate(z[None, :], th[None, :])[0][0] - casts[i]

        def jac(th, i=i):
            return mdl.evaluate(z[None, :], th[None, :])[1][0].T

        x0 = np.clip(theta0[i], lo[i] + 1e-9, hi[i] - 1e-9)
        ref = least_squares(res, x0, jac=jac, bounds=(lo[i], hi[i]), xtol=1e-14, ftol=1e-14)
        rss = 2 * ref.cost
        assert fit.rmse[i] ** 2 * z.size == pytest.approx(rss, rel=1e-6)
        pub = mdl.to_public(ref.x[None, :])[0]
        np.testing.assert_allclose(fit.values[i, :p], pub, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("name", ["six-parameter", "tanh", "logistic"])
def test_noise_free_recovery_to_one_in_a_million(name):
    mdl = MODELS[name]
    z = np.arange(0.0, 60.0, 0.25)
    if name == "six-parameter":
        pub = np.array([[20.0, 0.01, 0.9, 0.04, 14.0, 19.0, 27.0]])
    else:
        pub = np.array([[20.0, 0.01, 0.04, 5.0, 22.0, 2.0]])
    t = mdl.temperature(z[None, :], **mdl._kw(pub))[0]
    fit = fit_thermocline(z, t, model=name)
    assert fit.success and fit.column
    got = np.array([fit.model_params[k] for k in mdl.params])
    # the tolerance achieved (about 1e-8 m and °C); 1e-6 leaves room for the platform
    np.testing.assert_allclose(got, pub[0], rtol=0, atol=1e-6)
    # rmse_column: 1 m bin means of a curved T against T at their mean depth (~0.005 °C)
    assert fit.rmse < 1e-8 and fit.rmse_column < 0.01


class _UphillTanh(SigmoidModel):
    """A tanh model with the Jacobian's sign flipped: every step goes uphill."""

    def evaluate(self, z, theta):
        f, jac = super().evaluate(z, theta)
        return f, -jac


def test_a_stall_at_huge_damping_is_not_converged(monkeypatch):
    from ctdkit.thermocline import models

    monkeypatch.setitem(MODELS, "tanh", _UphillTanh("tanh"))
    # the uphill Jacobian is evaluate()'s: not the fused tanh kernel's
    monkeypatch.delitem(models.FUSED, "tanh", raising=False)
    z = np.arange(0.0, 60.0, 0.5)
    t = SigmoidProfile(z0=20.0, h=2.0).temperature(z) + 0.01 * np.sin(z)
    # ftol=0: no step is "predicted to gain nothing", so only the damping stops the cast;
    # every step is rejected until the damping passes STALL = 1e12 (about 23 iterations)
    opts = dict(starts=(1.0,), anchor=None, max_iter=300, ftol=0.0, xtol=0.0)
    fit = fit_arrays(z, t, "tanh", **opts)
    assert fit.status[0] == 3 and fit.n_iter[0] < 40  # stopped by the stall, not max_iter
    assert fit_thermocline(z, t, model="tanh", **opts).message.startswith(
        "did not converge: no downhill step left"
    )


# --------------------------------------------------------------------------- 5. the CLI
def test_cli_summary_line_and_json_rows_of_a_lake_chain(run_cli, shared_data):
    proc = run_cli("fit", shared_data / "lake/Sparkling.daily.wtr", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert len(rows) == 200
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ctdkit fit: fitted ")  # no warning per cast
    n_ok = sum(r["success"] for r in rows)
    assert lines[0].startswith(f"ctdkit fit: fitted {n_ok} of 200 casts: ")
    row = next(r for r in rows if r["success"] and r["message"] == "converged")
    assert row["n_levels"] >= 8 and row["rmse_column"] < 1.0 and row["z_max_gradient_stderr"] > 0


def test_cli_summary_line_puts_the_notes_on_fitted_casts_apart_from_the_failures():
    from types import SimpleNamespace

    from ctdkit.cli import fit as cli_fit

    # 3 fitted (one peak held, one without a column fit), 1 no thermocline, 1 poor fit
    status = np.array([0, 6, 0, 2, 5])
    fit = SimpleNamespace(
        status=status,
        success=np.isin(status, (0, 6)),
        column=np.array([True, True, False, False, False]),
        model="six-parameter",
    )
    assert cli_fit.summary_line(fit) == (
        "fitted 3 of 5 casts: 1 no thermocline, 1 poor fit (of the 3 fitted: 1 with the peak "
        "held at the binned maximum; 1 without a column fit, so without layer parameters)"
    )
    fit.status, fit.success = np.array([6]), np.array([True])
    fit.column = np.array([True])
    assert (
        cli_fit.summary_line(fit)
        == "fitted 1 of 1 cast (1 with the peak held at the binned maximum)"
    )


def test_cli_plot_of_a_file_of_one_cast_along_a_cast_dimension(run_cli, shared_data, tmp_path):
    # an Argo profile file holds its one cast along N_PROF: --plot needed --cast 0
    png = tmp_path / "fit.png"
    proc = run_cli("fit", shared_data / "argo/D2902269_009.nc", "--plot", png)
    assert proc.returncode == 0, proc.stderr
    assert png.stat().st_size > 0 and "choose it with --cast" not in proc.stderr


def test_cli_progress_bar_only_on_a_terminal(monkeypatch):
    from ctdkit.cli import fit as cli_fit

    z = np.arange(0.0, 40.0, 1.0)
    t = np.stack([20 - 4 * np.tanh((z - c) / 3) for c in np.linspace(10, 25, 12)])
    ds = ctdkit.stack_casts([ctdkit.make_profile(depth=z, temperature=x) for x in t])
    args = type("A", (), {"model": "tanh", "variable": "temperature", "prepare": True})()
    monkeypatch.setattr(cli_fit, "PROGRESS_CASTS", 5)
    monkeypatch.setattr(cli_fit, "PROGRESS_CHUNK", 5)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    chunked = cli_fit._fit(ds, args)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    whole = cli_fit._fit(ds, args)
    np.testing.assert_allclose(
        chunked.params["z_max_gradient"], whole.params["z_max_gradient"], rtol=0, atol=1e-9
    )
    assert chunked.cast.tolist() == whole.cast.tolist()
    assert cli_fit.summary_line(whole) == "fitted 12 of 12 casts"


def test_a_mixed_layer_of_one_level_reports_no_layer_parameters(monkeypatch):
    # an Argo-like cast: one level (5 m) in a 20 m mixed layer over a sharp logistic
    # thermocline at 25 m.  The column's mixed-layer line passes through one level: its
    # gradient and the surface temperature are not determined (on real 10 dbar Argo
    # profiles their standard errors were 1e5-1e8), so they are NaN with a note; a
    # second level (15 m) determines them (20.08 °C, 0.012 °C/m measured against 20 and 0)
    import ctdkit.thermocline.batch as batch

    prof = SigmoidProfile(
        kind="logistic", z0=25.0, h=2.0, t0=20.0, g_mixed=0.0, g_deep=0.01, delta_t=6.0
    )
    one, two = (
        np.r_[5.0, np.arange(20.0, 120.0, 2.0)],
        np.r_[5.0, 15.0, np.arange(20.0, 120.0, 2.0)],
    )
    noise = np.random.default_rng(1).normal

    fit = fit_thermocline(one, prof.temperature(one) + noise(0, 0.01, one.size))
    assert fit.success and fit.column
    assert np.isnan(fit.params["surface_temperature"]) and np.isnan(fit.params["gradient_above"])
    assert np.isnan(fit.stderr["surface_temperature"])
    assert "surface_temperature, gradient_above not reported (fewer than 2 levels" in fit.message
    assert fit.params["z_max_gradient"] == pytest.approx(25.0, abs=0.1)
    assert np.isfinite(fit.params["gradient_below"])
    monkeypatch.setattr(batch, "LAYER_LEVELS", 1)  # the rule before: one level was enough
    assert np.isfinite(
        fit_thermocline(one, prof.temperature(one) + noise(0, 0.01, one.size)).params[
            "surface_temperature"
        ]
    )
    monkeypatch.undo()

    rng = np.random.default_rng(1)
    fit = fit_thermocline(two, prof.temperature(two) + rng.normal(0, 0.01, two.size))
    assert fit.params["surface_temperature"] == pytest.approx(20.0, abs=0.15)
    assert abs(fit.params["gradient_above"]) < 0.03
