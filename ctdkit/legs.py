"""Split a depth record into monotone legs (down- and up-casts); numpy kernel."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike
from ctdkit._validation import as_float_array, check_positive

__all__ = ["LegLabels", "find_legs", "running_median"]


@dataclass(frozen=True)
class LegLabels:
    """Result of :func:`find_legs`.

    Attributes
    ----------
    leg : numpy.ndarray of int
        Leg number of every sample, ``-1`` for samples in no leg (surface soak
        before the first leg, NaN depth, a final stretch shorter than ``min_span``).
    direction : numpy.ndarray of int
        Direction of each leg: ``+1`` downward (depth increasing), ``-1`` upward.
    """

    leg: np.ndarray
    direction: np.ndarray

    @property
    def n_legs(self) -> int:
        """Number of legs found."""
        return int(self.direction.size)

    @property
    def used(self) -> np.ndarray:
        """Boolean mask of the samples that belong to a leg."""
        return self.leg >= 0


def find_legs(depth: ArrayLike, *, min_span: float = 2.0, median_window: int = 5) -> LegLabels:
    """Label the monotone legs of a vertical record by its depth reversals.

    A reversal is confirmed when the depth has moved back by at least
    ``min_span`` from the last extreme (hysteresis), so heave and small loops
    do not split a cast.  Depth is first smoothed by a running median of
    ``median_window`` samples, so that a single garbage scan (such as a first
    scan at 164 dbar) cannot create a leg.

    Parameters
    ----------
    depth : array_like
        Depth (or pressure) of each sample in time order [m], 1-D.  NaNs are
        labelled ``-1``.
    min_span : float, default 2.0
        Smallest vertical excursion that counts as a leg [m].
    median_window : int, default 5
        Running-median window [samples]; 1 disables smoothing.

    Returns
    -------
    LegLabels
        Leg number of each sample and the direction of each leg.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.r_[np.linspace(0, 10, 11), np.linspace(9, 0, 10)]
    >>> r = find_legs(z)
    >>> r.direction, r.leg[[0, 10, 11, 20]]
    (array([ 1, -1]), array([0, 0, 1, 1]))
    """
    z_all = as_float_array(depth, "depth", ndim=1)
    min_span = check_positive(min_span, "min_span")
    if isinstance(median_window, bool) or not (
        isinstance(median_window, (int, np.integer)) and median_window >= 1
    ):
        raise ValueError(
            f"median_window must be an integer >= 1 [samples] (1: no smoothing); "
            f"found {median_window!r}"
        )
    finite = np.isfinite(z_all)
    valid = None if finite.all() else np.flatnonzero(finite)  # None: every sample (no copy)
    raw = z_all if valid is None else z_all[valid]
    none = np.zeros(0, dtype=np.int64)
    if raw.size < 2:
        return LegLabels(np.full(z_all.shape, -1, dtype=np.int64), none)
    z = raw
    half = 0
    if median_window > 1 and z.size >= median_window:
        z = running_median(raw, int(median_window))
        half = int(median_window) // 2

    turns_arr = np.empty(z.size, dtype=np.int64)  # indices into z where a leg starts
    dirs_arr = np.empty(z.size, dtype=np.int64)
    n_turns, d, end = (_reversals_numba or _reversals)(
        np.ascontiguousarray(z), float(min_span), turns_arr, dirs_arr
    )
    turns = turns_arr[:n_turns].tolist()
    dirs = dirs_arr[:n_turns].tolist()
    if not turns:
        return LegLabels(np.full(z_all.shape, -1, dtype=np.int64), none)
    if half:  # move each turn, and the end, to the raw extreme near the smoothed one
        turns = [
            _raw_extreme(raw, i - half, i + half + 1, sgn)
            for i, sgn in zip(turns, dirs, strict=True)
        ]
        end = _raw_extreme(raw, turns[-1], end + half + 1, -d)  # the last leg's own extreme
        _drop_empty_legs(turns, dirs)
    while len(turns) > 1 and end <= turns[-1]:  # the last leg lost its samples: drop it
        end = turns.pop()
        dirs.pop()
    bounds = [*turns, end]
    lab = np.full(z.size, -1, dtype=np.int64)
    for k in range(len(turns)):  # a leg owns the extreme where it ends
        lab[bounds[k] + (1 if k else 0) : bounds[k + 1] + 1] = k
    labels: np.ndarray = lab
    if valid is not None:
        labels = np.full(z_all.shape, -1, dtype=np.int64)
        labels[valid] = lab
    return LegLabels(labels, np.asarray(dirs, dtype=np.int64))


def running_median(values: ArrayLike, window: int) -> np.ndarray:
    """Running median of a 1-D record over ``window`` samples, mirrored at the ends.

    The same as ``scipy.ndimage.median_filter(values, size=window, mode="mirror")``
    (which it calls for an even window, or without numba); an odd window runs a
    compiled loop, about 10x faster on long records.

    Parameters
    ----------
    values : array_like
        1-D record (the compiled loop takes finite values; others go to scipy).
    window : int
        Window length [samples].

    Returns
    -------
    numpy.ndarray
        The median of ``values[i - window//2 : i + window//2 + 1]`` at each ``i``.

    Examples
    --------
    >>> running_median([0.0, 1.0, 164.0, 3.0, 4.0, 5.0], 3)
    array([1., 1., 3., 4., 4., 5.])
    """
    x = np.ascontiguousarray(as_float_array(values, "values", ndim=1))
    kernel = _running_median_numba if window % 2 == 1 and x.size >= window else None
    if kernel is None or not (np.isfinite(x.min()) and np.isfinite(x.max())):  # NaN, inf: scipy
        from scipy import ndimage  # here, not at import: scipy.ndimage costs ~0.2 s

        return ndimage.median_filter(x, size=window, mode="mirror")
    out = np.empty_like(x)
    kernel(x, window, out)
    return out


def _running_median_loop(x, window, out) -> None:  # noqa: ANN001
    """Odd-``window`` running median, mirrored ends (compiled by numba).

    A sorted copy of the window slides along: each step removes the sample that
    leaves and inserts the one that enters (``window`` moves at most).
    """
    half = window // 2
    n = x.size
    buf = np.empty(window)
    for j in range(window):  # the first window, by insertion sort
        k = j - half
        v = x[-k if k < 0 else (2 * (n - 1) - k if k >= n else k)]  # 'mirror' ends
        m = j
        while m > 0 and buf[m - 1] > v:
            buf[m] = buf[m - 1]
            m -= 1
        buf[m] = v
    out[0] = buf[half]
    for i in range(1, n):
        k = i - 1 - half
        old = x[-k if k < 0 else k]
        k = i + half
        new = x[2 * (n - 1) - k if k >= n else k]
        p = 0
        while buf[p] != old:
            p += 1
        if new >= old:
            while p + 1 < window and buf[p + 1] < new:
                buf[p] = buf[p + 1]
                p += 1
        else:
            while p > 0 and buf[p - 1] > new:
                buf[p] = buf[p - 1]
                p -= 1
        buf[p] = new
        out[i] = buf[half]


_running_median_numba = njit(_running_median_loop)


def _drop_empty_legs(turns: list[int], dirs: list[int]) -> None:
    """Drop the legs that moving the turns to the raw extremes left without samples, in place.

    Leg 0 holds samples ``turns[0] … turns[1]``, leg k > 0 ``turns[k] + 1 … turns[k+1]``;
    a reversal shorter than the median window can put a turn at or before the one of the
    leg before.  An empty first leg is dropped; an empty leg k > 0 is dropped together
    with the turn after it, so legs k − 1 and k + 1 (same direction) become one.
    """
    k = 0
    while k < len(turns) - 1:
        if turns[k + 1] > turns[k] or (k == 0 and turns[1] == turns[0]):
            k += 1
        elif k == 0:
            del turns[0], dirs[0]
        else:
            del turns[k : k + 2], dirs[k : k + 2]
            k -= 1


def _raw_extreme(raw: np.ndarray, lo: int, hi: int, sign: int) -> int:
    """Index of the raw minimum (``sign=+1``) or maximum (``-1``) in ``raw[lo:hi]`` (clipped).

    The last one on ties, so a leg starts after a flat extreme (e.g. a surface soak).
    """
    lo, hi = max(lo, 0), min(hi, raw.size)
    seg = raw[lo:hi] * sign
    return lo + int(np.flatnonzero(seg == seg.min())[-1])


def _reversals(z, min_span, turns, dirs):  # noqa: ANN001, ANN202
    """Hysteresis walk of :func:`find_legs` (compiled by numba when installed).

    Writes the start index and direction of each leg into ``turns`` and
    ``dirs`` (preallocated, ``z.size`` long) and returns ``(n_legs, d, end)``:
    the number of legs, the direction of the last one (0: none) and the index
    of its extreme, where the last leg ends (samples after it, a stretch
    shorter than ``min_span``, are in no leg).
    """
    n = 0
    d = 0
    imax = imin = 0
    for i in range(1, z.size):
        zi = z[i]
        if d == 0:  # ties move the extreme forward: a soak before the leg is in no leg
            if zi >= z[imax]:
                imax = i
            if zi <= z[imin]:
                imin = i
            if zi - z[imin] >= min_span:
                turns[n], dirs[n], n = imin, 1, n + 1
                d, imax = 1, i
            elif z[imax] - zi >= min_span:
                turns[n], dirs[n], n = imax, -1, n + 1
                d, imin = -1, i
        elif d == 1:
            if zi >= z[imax]:
                imax = i
            elif z[imax] - zi >= min_span:
                turns[n], dirs[n], n = imax, -1, n + 1
                d, imin = -1, i
        else:
            if zi <= z[imin]:
                imin = i
            elif zi - z[imin] >= min_span:
                turns[n], dirs[n], n = imin, 1, n + 1
                d, imax = 1, i
    return n, d, (imax if d == 1 else imin)


_reversals_numba = njit(_reversals)
