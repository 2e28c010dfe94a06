"""Compiled kernels of the thermocline fit against their numpy reference: the same bits.

Each kernel moved into numba (``ctdkit/_numba.py``) keeps the numpy code it
replaced; these tests run both on the same input (seeded, and hypothesis
examples with duplicate depths, NaN queries and short casts) and require equal
output, NaN where NaN.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctdkit.thermocline import batch, guess, models, rows

needs_numba = pytest.mark.skipif(rows.INTERP_LOOP is None, reason="numba not installed")
#: Hypothesis examples: casts, levels (1-14) and a seed for the values.
small = given(n=st.integers(1, 6), m=st.integers(1, 14), seed=st.integers(0, 2**32 - 1))


def _both(module, loop, func, *args):
    """``func(*args)`` with the compiled loop ``module.loop`` and with the numpy path."""
    compiled = func(*args)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(module, loop, None)
        reference = func(*args)
    return compiled, reference


def _equal(a, b):
    for x, y in zip(a, b, strict=True):
        assert np.asarray(x).dtype == np.asarray(y).dtype
        np.testing.assert_array_equal(x, y)


def _casts(rng, n, m):
    """Sorted casts (valid levels first, NaN after) with some duplicate depths and short rows."""
    z = np.sort(rng.uniform(0, 50, (n, m)).round(1), axis=-1)
    t = 20 - 0.1 * z + rng.normal(0, 0.05, z.shape)
    nvalid = rng.integers(0, m + 1, n)
    gone = np.arange(m)[None, :] >= nvalid[:, None]
    z[gone], t[gone] = np.nan, np.nan
    return z, t, nvalid


@needs_numba
def test_interp_rows_compiled_equals_numpy():
    rng = np.random.default_rng(5)
    z, t, nvalid = _casts(rng, 300, 40)
    zq = rng.uniform(-5, 55, (300, 25))
    zq[rng.random(zq.shape) < 0.05] = np.nan
    zq[:, 0] = z[:, 0]  # on a level, and on a duplicated one
    a, b = _both(rows, "INTERP_LOOP", rows.interp_rows, zq, z, t, nvalid)
    assert np.isfinite(b).sum() > 2000  # the test interpolates, not only NaN
    np.testing.assert_array_equal(a, b)


@needs_numba
@settings(max_examples=60, deadline=None)
@small
def test_interp_rows_compiled_equals_numpy_hypothesis(n, m, seed):
    rng = np.random.default_rng(seed)
    z, t, nvalid = _casts(rng, n, m + 1)
    q = int(rng.integers(1, 9))
    zq = np.where(rng.random((n, q)) < 0.2, np.nan, rng.uniform(-5, 55, (n, q)).round(1))
    _equal(*_both(rows, "INTERP_LOOP", rows.interp_rows, zq, z, t, nvalid))


@pytest.mark.skipif(models.SIX_TEMPERATURE is None, reason="numba not installed")
def test_six_temperature_compiled_equals_numpy():
    # to rounding: u³ is u·u·u in the kernel and numpy's pow in temperature() (<= 1 ulp)
    rng = np.random.default_rng(8)
    n = 400
    zm, ha, hb = rng.uniform(10, 90, n), rng.uniform(0.5, 20, n), rng.uniform(0.5, 20, n)
    pub = np.stack(
        [
            rng.uniform(5, 28, n),
            rng.uniform(-0.01, 0.02, n),
            rng.uniform(0.05, 2.0, n),
            rng.uniform(0, 0.02, n),
            zm - ha,
            zm,
            zm + hb,
        ],
        axis=-1,
    )
    pub[0, 4] = pub[0, 5]  # a zero width: ±inf/NaN as numpy, no ZeroDivisionError
    z = rng.uniform(0, 120, (n, 60))
    z[:, 0] = zm  # at the peak
    mdl = models.MODELS["six-parameter"]
    with np.errstate(divide="ignore", invalid="ignore"):
        ref = mdl.temperature(z, **mdl._kw(pub))
    out = models.SIX_TEMPERATURE(z, pub, np.empty(z.shape))
    np.testing.assert_array_equal(np.isnan(out), np.isnan(ref))
    np.testing.assert_allclose(out, ref, rtol=1e-14, atol=1e-13)


@pytest.mark.skipif(guess.SMOOTH_LOOP is None, reason="numba not installed")
@settings(max_examples=60, deadline=None)
@small
def test_smoothed_gradient_compiled_equals_numpy(n, m, seed):
    # the despiking median and the 1-2-1 gradient: the same bits, NaN and spikes included
    rng = np.random.default_rng(seed)
    q = m + 2
    tq = 20 - 0.1 * np.arange(q) + rng.normal(0, 0.05, (n, q))
    tq[rng.random(tq.shape) < 0.15] = np.nan
    tq[rng.random(tq.shape) < 0.1] += 5.0  # spikes
    dz = rng.choice([0.25, 1.0, 2.0], n)
    _equal(*_both(guess, "SMOOTH_LOOP", guess.smoothed_gradient, tq, dz))


@pytest.mark.skipif(rows.NOISE_LOOP is None, reason="numba not installed")
@settings(max_examples=60, deadline=None)
@small
def test_noise_level_compiled_equals_numpy(n, m, seed):
    # the median |Δ²T| of the valid triples: the same bits (no valid triple: NaN)
    rng = np.random.default_rng(seed)
    m = m + 2
    t = 20 - 0.1 * np.arange(m) + rng.normal(0, 0.05, (n, m))
    w = np.where(rng.random((n, m)) < 0.2, 0.0, 1.0)
    t[rng.random(t.shape) < 0.05] = np.nan  # a NaN with weight > 0 sorts as numpy's
    a, b = _both(rows, "NOISE_LOOP", rows.noise_level, t, w)
    np.testing.assert_array_equal(a, b)


@pytest.mark.skipif(batch.GATHER_LOOP is None, reason="numba not installed")
@settings(max_examples=60, deadline=None)
@small
def test_gather_window_compiled_equals_numpy(n, m, seed):
    # each cast's window packed into the first columns: the same arrays (empty windows too)
    rng = np.random.default_rng(seed)
    zs = np.sort(rng.uniform(0, 50, (n, m)), axis=-1)
    ts = rng.normal(10, 2, (n, m))
    ts[rng.random(ts.shape) < 0.1] = np.nan
    ws = rng.choice([0.0, 1.0, 2.5], (n, m))
    inwin = rng.random((n, m)) < rng.uniform(0, 1)
    _equal(*_both(batch, "GATHER_LOOP", batch.gather_window, zs, ts, ws, inwin))


@needs_numba
@pytest.mark.parametrize("p", [4, 7])
def test_small_solver_solves_and_equals_its_python_source(p):
    # the compiled loop's solver (its size a compile-time constant, loops unrolled): the
    # solution of a x = b, bit for bit that of the same code run as Python (same operations
    # in the same order: no fused multiply-add, no reordering), and pinv for a singular a
    from ctdkit.thermocline import solver

    solve = solver.small_solver(p)
    rng = np.random.default_rng(p)
    m, x, xp = np.empty((p, p)), np.empty(p), np.empty(p)
    for _ in range(40):
        a, b = rng.normal(size=(p, p)), rng.normal(size=p)  # pivoting on most rows
        assert solve(a, b, m, x) and solve.py_func(a, b, m.copy(), xp)
        np.testing.assert_array_equal(x, xp)
        np.testing.assert_allclose(a @ x, b, atol=1e-9 * np.abs(a).sum())
    a[:, -1] = 0.0  # singular: the last pivot is zero
    assert not solve(a, b, m, x)
    np.testing.assert_allclose(x, np.linalg.pinv(a) @ b, rtol=1e-12)


@needs_numba
def test_cholesky_solver_agrees_with_the_elimination_and_refuses_an_indefinite_matrix():
    # the damped step's solver: on positive definite systems (J^T W J plus a positive
    # diagonal, as the Levenberg-Marquardt step's) the elimination's solution to rounding;
    # a matrix that is not positive definite is refused (False: the loop then eliminates)
    from ctdkit.thermocline import solver

    chol, ge = solver.cholesky_solver(7), solver.small_solver(7)
    rng = np.random.default_rng(3)
    m, x, y = np.empty((7, 7)), np.empty(7), np.empty(7)
    for _ in range(40):
        j = rng.normal(size=(7, 30)) * rng.uniform(0.01, 100, (7, 1))
        a = j @ j.T
        a += 1e-3 * np.diag(np.diag(a))
        b = rng.normal(size=7)
        assert chol(a, b, m, x) and ge(a, b, m, y)
        np.testing.assert_allclose(x, y, rtol=1e-8, atol=1e-12 * np.abs(y).max())
    a = rng.normal(size=(7, 7))
    a = a + a.T  # symmetric, indefinite
    assert not chol(a, b, m, x)
    assert not chol(np.full((7, 7), np.nan), b, m, x)
