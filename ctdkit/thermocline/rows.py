"""Row-wise helpers shared by the guess, the fitter and the descriptors (casts along axis 0)."""

from __future__ import annotations

import numpy as np

from ctdkit._typing import FloatArray

__all__ = ["interp_rows", "noise_level", "sort_rows"]


def sort_rows(z: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Sort each cast by depth, invalid samples last (as NaN)."""
    valid = np.isfinite(z) & np.isfinite(t)
    if valid.all() and (z.shape[-1] < 2 or bool((z[:, 1:] > z[:, :-1]).all())):
        return z, t, valid
    key = np.where(valid, z, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")
    zs = np.take_along_axis(np.where(valid, z, np.nan), order, axis=-1)
    ts = np.take_along_axis(np.where(valid, t, np.nan), order, axis=-1)
    return zs, ts, np.take_along_axis(valid, order, axis=-1)


def interp_rows(zq: FloatArray, z: FloatArray, t: FloatArray, nvalid: np.ndarray) -> FloatArray:
    """Linear interpolation of each row (sorted, valid first) at depths ``zq`` (n, q).

    NaN outside each row's depth range.
    """
    n, m = z.shape
    fz = np.isfinite(z)
    if n == 0 or m < 2 or not fz.any():  # fewer than two levels: nothing to interpolate
        return np.full(zq.shape, np.nan)
    z_min = float(z[fz].min())
    span = float(z[fz].max()) - z_min
    big = span + 4.0
    # searchsorted on all rows at once: row i lives in [i·big, (i+1)·big)
    key = np.where(fz, z - z_min + 1.0, span + 3.0) + big * np.arange(n)[:, None]
    with np.errstate(invalid="ignore"):
        qk = np.clip(np.where(np.isfinite(zq), zq - z_min + 1.0, 0.0), 0.0, span + 2.0)
    qk = qk + big * np.arange(n)[:, None]
    k = np.searchsorted(key.ravel(), qk.ravel(), side="right").reshape(zq.shape)
    k = k - m * np.arange(n)[:, None]
    k = np.clip(k, 1, np.maximum(nvalid - 1, 1)[:, None])
    z0 = np.take_along_axis(z, k - 1, axis=-1)
    z1 = np.take_along_axis(z, k, axis=-1)
    t0 = np.take_along_axis(t, k - 1, axis=-1)
    t1 = np.take_along_axis(t, k, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        w = (zq - z0) / (z1 - z0)
        out = t0 + w * (t1 - t0)
    lo = z[:, :1]
    hi = np.take_along_axis(z, np.maximum(nvalid - 1, 0)[:, None], axis=-1)
    return np.where((zq >= lo) & (zq <= hi), out, np.nan)


def noise_level(t: FloatArray, w: FloatArray) -> FloatArray:
    """Robust noise level of each windowed cast: 1.4826·median|Δ²T|/√6 [°C] (NaN if < 3 levels)."""
    d2 = np.abs(t[:, 2:] - 2.0 * t[:, 1:-1] + t[:, :-2])
    ok = (w[:, 2:] > 0) & (w[:, 1:-1] > 0) & (w[:, :-2] > 0)
    # median of the valid values of each row: sort with the invalid ones last (as inf)
    a = np.sort(np.where(ok, d2, np.inf), axis=-1)
    c = ok.sum(-1)[:, None]
    if a.shape[-1] == 0:
        return np.full(t.shape[0], np.nan)
    lo = np.take_along_axis(a, np.maximum((c - 1) // 2, 0), axis=-1)[:, 0]
    hi = np.take_along_axis(a, np.maximum(c // 2, 0), axis=-1)[:, 0]
    return np.where(c[:, 0] > 0, 1.4826 / np.sqrt(6.0) * 0.5 * (lo + hi), np.nan)
