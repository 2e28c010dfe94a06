"""Casts the sigmoid describes keep their first six-parameter start (issue 13 item 3)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ctdkit
import ctdkit.thermocline.batch as batch
from ctdkit import fit_thermocline
from ctdkit.analytic import SigmoidProfile
from ctdkit.thermocline import fit_arrays
from ctdkit.thermocline.guess import guess_sorted
from ctdkit.thermocline.models import get_model
from ctdkit.thermocline.solver import nonlinear_fit, width_pairs


def _tanh_casts(n, seed):
    """Tanh thermoclines (scale 1-8 m) between linear layers, 1 m grid, σ = 0.01 °C."""
    rng = np.random.default_rng(seed)
    z = np.arange(200.0)
    prof = SigmoidProfile(
        kind="tanh",
        z0=rng.uniform(20, 150, n)[:, None],
        h=rng.uniform(1.0, 8.0, n)[:, None],
        t0=20.0,
        delta_t=rng.uniform(2, 8, n)[:, None],
        g_mixed=rng.uniform(0, 0.01, n)[:, None],
        g_deep=rng.uniform(0, 0.03, n)[:, None],
    )
    return z, prof.temperature(z[None, :]) + rng.normal(0.0, 0.01, (n, z.size))


@pytest.mark.parametrize("seed", [8, 9])
def test_settled_casts_skip_the_restarts_and_keep_every_peak(monkeypatch, seed):
    # the sigmoid describes these casts to their noise: its peak is reported wherever its
    # AIC beats the six-parameter fit's, with or without that fit's 24 further starts and
    # held refit.  Without them: half the iterations (measured 30 against 61 and 28 against
    # 52 a cast), the same peak on every cast (measured: bit for bit), the same statuses and
    # peak models, the column stage's parameters within 0.02 m (measured 0.014 m, z_bottom)
    z, t = _tanh_casts(60, seed)
    fast = fit_arrays(z, t)
    monkeypatch.setattr(batch, "SETTLED", None)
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
    monkeypatch.setattr(batch, "SETTLED", None)
    full = fit_arrays(z, t)
    np.testing.assert_array_equal(fast.values, full.values)
    np.testing.assert_array_equal(fast.n_iter, full.n_iter)


def test_coarse_glider_legs_keep_their_restarts(shared_data, monkeypatch):
    # voto_nrt legs 24 and 33 (3-3.5 m level spacing): the sigmoid fits them to their noise,
    # but with a scale of 1.6 and 0.4 level spacings (measured) its peak is not resolved.
    # SETTLED (3 spacings) leaves them their restarts: the fit of every start, bit for bit;
    # without the resolution clause (0) the sigmoid's peak replaces the binned-maximum one
    # (34.1 -> 38.9 m and 36.8 -> 37.3 m; bench_real_casts: voto_nrt within 1 m 15 -> 14)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(shared_data / "glider" / "voto_nrt.nc")
    ds = ds.isel(sample=np.flatnonzero(np.isfinite(ds["depth"].values)))
    legs = ctdkit.split_legs(ds, min_span=5.0)
    casts = [legs.isel(sample=np.flatnonzero(legs["leg"].values == k)) for k in (24, 33)]

    def peaks(settled):
        monkeypatch.setattr(batch, "SETTLED", settled)
        fits = [fit_thermocline(c) for c in casts]
        return np.array([[float(v) for v in f.params.values()] for f in fits])

    default, full, unresolved = peaks(3.0), peaks(None), peaks(0.0)
    i = list(fit_thermocline(casts[0]).params).index("z_max_gradient")
    assert np.isfinite(default[:, i]).all()
    np.testing.assert_array_equal(default, full)
    assert (np.abs(unresolved[:, i] - full[:, i]) > 0.4).all()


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


def test_one_start_fit_is_the_first_start_of_the_batch():
    # peak_fits fits one start per model; a settled cast's six-parameter fit is the first
    # start of nonlinear_fit: both are nonlinear_fit with settled casts left alone
    z, t = _tanh_casts(6, 2)
    six = get_model("six-parameter")
    g = guess_sorted(np.broadcast_to(z, t.shape), t, np.full(6, z.size))
    lo, hi = np.zeros(6), np.full(6, 199.0)
    lm = dict(loss="linear", f_scale=0.05, max_iter=300, ftol=1e-8, xtol=1e-8)
    w = np.ones_like(t)
    zz = np.broadcast_to(z, t.shape)
    starts = width_pairs((1.0, 0.5, 2.0))
    one = nonlinear_fit(six, zz, t, w, g, lo, hi, lm, starts[:1], None)
    kept = nonlinear_fit(six, zz, t, w, g, lo, hi, lm, starts, None, settled=np.ones(6, bool))
    for a, b in zip(one, kept, strict=True):
        np.testing.assert_array_equal(a, b)
    every = nonlinear_fit(six, zz, t, w, g, lo, hi, lm, starts, None)
    assert (every[4] > one[4]).all()
