"""Row-wise helpers shared by the guess, the fitter and the descriptors (casts along axis 0)."""

from __future__ import annotations

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import FloatArray

__all__ = ["INTERP_LOOP", "NOISE_LOOP", "interp_rows", "noise_level", "sort_rows"]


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
    if INTERP_LOOP is not None:
        out = np.empty(zq.shape)
        INTERP_LOOP(np.ascontiguousarray(zq), z, t, nvalid.astype(np.int64), z_min, span, out)
        return out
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


def _interp_rows_loop(zq, z, t, nvalid, z_min, span, out):
    """The loop of :func:`interp_rows` (numba): the same bracketing levels and formula.

    So the same bits: a level counts as at or above a query when
    ``(z - z_min + 1) + big·i <= (q - z_min + 1) + big·i``, the keys of the numpy
    path's one ``searchsorted`` over every row (the same rounding); the rows are
    sorted, so the count is a binary search per query.
    """
    n, m = z.shape
    big = span + 4.0
    for i in range(n):
        off = big * i
        # the valid levels come first; the others' key (span + 3) exceeds every query's
        nv = 0
        for j in range(m):
            if np.isfinite(z[i, j]):
                nv += 1
            else:
                break
        top = max(nvalid[i] - 1, 1)
        lo, hi = z[i, 0], z[i, max(nvalid[i] - 1, 0)]
        for c in range(zq.shape[1]):
            q = zq[i, c]
            qk = q - z_min + 1.0 if np.isfinite(q) else 0.0
            qk = min(max(qk, 0.0), span + 2.0) + off
            a, b = 0, nv  # number of keys <= qk, in [a, b]
            while a < b:
                mid = (a + b) // 2
                if (z[i, mid] - z_min + 1.0) + off <= qk:
                    a = mid + 1
                else:
                    b = mid
            k = min(max(a, 1), top)
            z0, z1 = z[i, k - 1], z[i, k]
            num, den = q - z0, z1 - z0
            if den != 0.0:
                w = num / den
            elif num == 0.0 or num != num:  # 0/0 or NaN/0, as numpy (no ZeroDivisionError)
                w = np.nan
            else:
                w = np.copysign(np.inf, num) * np.copysign(1.0, den)
            v = t[i, k - 1] + w * (t[i, k] - t[i, k - 1])
            out[i, c] = v if q >= lo and q <= hi else np.nan


#: The compiled loop of :func:`interp_rows` (None without numba: the numpy path).
INTERP_LOOP = njit(_interp_rows_loop)


def noise_level(t: FloatArray, w: FloatArray) -> FloatArray:
    """Robust noise level of each windowed cast: 1.4826·median|Δ²T|/√6 [°C] (NaN if < 3 levels)."""
    if NOISE_LOOP is not None and t.shape[-1] > 2:
        return NOISE_LOOP(np.ascontiguousarray(t), np.ascontiguousarray(w), np.empty(t.shape[0]))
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


def _noise_loop(t, w, out):
    """The loop of :func:`noise_level` (numba): the same |Δ²T| and middle values (same bits)."""
    n, m = t.shape
    d2 = np.empty(m - 2)
    for i in range(n):
        c = 0
        for k in range(m - 2):
            if w[i, k + 2] > 0 and w[i, k + 1] > 0 and w[i, k] > 0:
                d2[k] = abs(t[i, k + 2] - 2.0 * t[i, k + 1] + t[i, k])
                c += 1
            else:
                d2[k] = np.inf  # as the numpy path: invalid last (before NaN)
        if c == 0:
            out[i] = np.nan
            continue
        a = np.sort(d2)
        out[i] = 1.4826 / np.sqrt(6.0) * 0.5 * (a[(c - 1) // 2] + a[c // 2])
    return out


#: The compiled loop of :func:`noise_level` (None without numba: the numpy path).
NOISE_LOOP = njit(_noise_loop)
