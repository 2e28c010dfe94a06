"""Casts the sigmoid describes keep their first six-parameter start (issue 13 item 3)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ctdkit
import ctdkit.thermocline.batch as batch
from ctdkit import fit_thermocline
from ctdkit.thermocline import fit_arrays
from ctdkit.thermocline.guess import guess_sorted
from ctdkit.thermocline.models import get_model
from ctdkit.thermocline.solver import cast_noise, nonlinear_fit, restart_cases


@pytest.mark.parametrize("seed", [8, 9])
def test_settled_casts_skip_the_restarts_and_keep_every_peak(monkeypatch, seed, tanh_casts):
    # the sigmoid describes these casts to their noise: its peak is reported wherever its
    # AIC beats the six-parameter fit's, with or without that fit's 24 further starts and
    # held refit.  Without them: half the iterations (measured 30 against 61 and 28 against
    # 52 a cast), the same peak on every cast (measured: bit for bit), the same statuses and
    # peak models, the column stage's parameters within 0.02 m (measured 0.014 m, z_bottom)
    z, t = tanh_casts(60, seed)
    fast = fit_arrays(z, t)
    monkeypatch.setattr(batch, "SETTLE", False)
    full = fit_arrays(z, t)
    i = fast.names.index("z_max_gradient")
    assert fast.success.all() and (fast.peak_model == "tanh").all()
    np.testing.assert_allclose(fast.values[:, i], full.values[:, i], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fast.status, full.status)
    np.testing.assert_array_equal(fast.peak_model, full.peak_model)
    np.testing.assert_allclose(fast.values, full.values, rtol=0, atol=0.02)
    assert fast.n_iter.mean() < 0.6 * full.n_iter.mean()


def test_casts_of_the_six_parameter_model_are_not_settled(monkeypatch):
    # the sigmoid does not describe a six-parameter cast to its noise: every restart runs
    rng = np.random.default_rng(5)
    z = np.arange(150.0)
    n = 30
    pub = np.stack(
        [
            np.full(n, 22.0),
            rng.uniform(0, 0.02, n),
            rng.uniform(0.2, 1.0, n),
            rng.uniform(0, 0.02, n),
            np.full(n, 30.0),
            rng.uniform(36, 44, n),
            np.full(n, 60.0),
        ],
        axis=-1,
    )
    six = get_model("six-parameter")
    t = six.temperature(np.broadcast_to(z, (n, z.size)), **six._kw(pub))
    t = t + rng.normal(0.0, 0.01, t.shape)
    fast = fit_arrays(z, t)
    monkeypatch.setattr(batch, "SETTLE", False)
    full = fit_arrays(z, t)
    np.testing.assert_array_equal(fast.values, full.values)
    np.testing.assert_array_equal(fast.n_iter, full.n_iter)


def test_coarse_glider_legs_keep_their_restarts(shared_data, monkeypatch):
    # voto_nrt legs 1, 24, 27, 33, 34 (3-4 m level spacing): the sigmoid fits them to their
    # noise, but its peak is not resolved (scale 0.25-1.6 level spacings) and the first
    # six-parameter start misses them by more than the noise and the shape's misfit: they
    # keep their restarts (the fit of every start, bit for bit).  A rule that skipped every
    # restart of a settled cast moved the peaks of legs 24 and 33 (34.1 -> 38.9 m,
    # 36.8 -> 37.3 m; bench_real_casts: voto_nrt within 1 m 15 -> 14)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(shared_data / "glider" / "voto_nrt.nc")
    ds = ds.isel(sample=np.flatnonzero(np.isfinite(ds["depth"].values)))
    legs = ctdkit.split_legs(ds, min_span=5.0)
    casts = [legs.isel(sample=np.flatnonzero(legs["leg"].values == k)) for k in (1, 24, 27, 33, 34)]

    def params(settle):
        monkeypatch.setattr(batch, "SETTLE", settle)
        return np.array([[float(v) for v in fit_thermocline(c).params.values()] for c in casts])

    default, full = params(True), params(False)
    i = list(fit_thermocline(casts[0]).params).index("z_max_gradient")
    assert np.isfinite(default[:, i]).all()
    np.testing.assert_array_equal(default, full)


def test_a_rising_sigmoid_does_not_settle_a_weak_thermocline(monkeypatch):
    # a weak, wide six-parameter thermocline (0.05 °C/m over 62-102 m, σ = 0.01 °C; cast 2947
    # of the benchmark's model-generated set): the tanh window fit reaches the noise with
    # the step reversed (delta_t < 0, on a steep deep layer), 4.2 m from the true peak; such
    # a fit does not settle the cast (delta_t > 0 required): every restart, the peak of
    # every start
    six = get_model("six-parameter")
    pub = np.array([[16.342, 9.125e-04, 0.05229, 0.019349, 62.351, 74.818, 101.672]])
    z, n = np.arange(200.0), 20
    t = six.temperature(np.broadcast_to(z, (n, z.size)), **six._kw(np.repeat(pub, n, 0)))
    t = t + np.random.default_rng(0).normal(0.0, 0.01, t.shape)
    seen = {}

    def spy(fits, g, tt, w):
        _, v, _, r, _ = fits[0]
        seen["rising"] = (v[:, 3] < 0) & (r <= (2 * cast_noise(g, tt, w)) ** 2 * w.sum(-1))
        seen["settled"] = settled(fits, g, tt, w)
        return seen["settled"]

    settled = batch.settled_casts
    monkeypatch.setattr(batch, "settled_casts", spy)
    fit = fit_arrays(z, t)
    assert seen["rising"].mean() > 0.8 and not seen["settled"].any()
    monkeypatch.setattr(batch, "SETTLE", False)
    np.testing.assert_array_equal(fit.values, fit_arrays(z, t).values)


def test_settled_casts_are_restarted_for_their_rmse_only(tanh_casts):
    # the restart rule of a settled cast: its RMSE beyond the noise and the shape's misfit
    # (restart_cases with shape=True and a held peak: the column stage's rule), not its
    # peak's distance from the binned maximum
    z, t = tanh_casts(40, 3)
    six = get_model("six-parameter")
    zz = np.broadcast_to(z, t.shape)
    g = guess_sorted(zz, t, np.full(t.shape[0], z.size))
    lo, hi = np.zeros(t.shape[0]), np.full(t.shape[0], 199.0)
    lm = dict(loss="linear", f_scale=0.05, max_iter=300, ftol=1e-8, xtol=1e-8)
    w = np.ones_like(t)
    val, _, rss, _, _ = nonlinear_fit(six, zz, t, w, g, lo, hi, lm, ((1.0, 1.0),), None)
    theta = six.from_public(val[:, : len(six.params)])
    args = (six, g, t, w, rss, theta, lo, hi, 2.0)
    free = restart_cases(*args)
    settled = restart_cases(*args, settled=np.ones(t.shape[0], bool))
    rmse_only = restart_cases(*args, peak=(lo, hi), shape=True)
    np.testing.assert_array_equal(settled, rmse_only)
    assert (free >= settled).all() and free.sum() > settled.sum()


def test_covariance_of_a_stack_with_a_singular_matrix():
    # a cast whose normal matrix is singular (a layer without levels: a zero column) in a
    # stack: its covariance by pinv, the other casts' as alone (inv), within 1e-12 of the
    # pinv of the whole stack (what the covariance was before: ~25 µs a cast)
    from ctdkit.thermocline.solver import _inverse

    rng = np.random.default_rng(3)
    j = rng.normal(size=(50, 7, 20))
    a = np.matmul(j, j.transpose(0, 2, 1))
    a[7, 3, :], a[7, :, 3] = 0.0, 0.0
    a[31] = 0.0
    got = _inverse(a)
    np.testing.assert_allclose(got, np.linalg.pinv(a), rtol=1e-9, atol=1e-12)
    regular = np.setdiff1d(np.arange(50), [7, 31])
    np.testing.assert_array_equal(got[regular], np.linalg.inv(a[regular]))
    np.testing.assert_array_equal(_inverse(a[regular]), np.linalg.inv(a[regular]))
