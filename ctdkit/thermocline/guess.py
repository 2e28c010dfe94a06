"""Initial guess of a thermocline fit from the binned gradient (vectorised across casts)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array
from ctdkit.thermocline.descriptors import thermocline_depth
from ctdkit.thermocline.rows import interp_rows, noise_level, sort_rows

__all__ = [
    "COARSENING",
    "EDGE_FRACTION",
    "FINE_QUANTILE",
    "SMOOTH_LOOP",
    "STEP_RISE",
    "Guess",
    "guess_sorted",
    "initial_guess",
    "smoothed_gradient",
]


@dataclass(frozen=True)
class Guess:
    """Starting values from the binned gradient (arrays of shape ``(n_casts,)``).

    Attributes
    ----------
    z_max, g_max : numpy.ndarray
        Depth [m] and value [°C/m] of the peak of the smoothed gradient over the
        step that holds the maximum of the 1 m-binned gradient
        (:func:`thermocline_depth`): which step of a staircase is "the" thermocline.
    z_top, z_bottom : numpy.ndarray
        Depths where the gradient falls to half its peak (above the background) [m].
    g_above, g_below : numpy.ndarray
        Mean gradient of the mixed layer above / the layer below [°C/m] (the plateaus).
    t0 : numpy.ndarray
        Surface temperature extrapolated along the mixed layer [°C].
    delta_t : numpy.ndarray
        Temperature drop between ``z_top`` and ``z_bottom`` [°C].
    spacing : numpy.ndarray
        Median level spacing [m] (the :data:`FINE_QUANTILE` percentile where the
        levels coarsen with depth, :data:`COARSENING`): the step of the guess grid.
    noise : numpy.ndarray
        Noise of the cast's temperatures, 1.4826·median|Δ²T|/√6 over all its
        levels [°C] (robust to the thermocline and to the steps of a staircase).
    z_anchor : numpy.ndarray
        Depth of the maximum of the 1 m-binned gradient of the median-filtered
        cast (:func:`thermocline_depth`; the levels themselves when they are 1 m
        apart or more) [m], where a stepped cast's fit may hold its peak.
    step_top, step_bottom : numpy.ndarray
        Depths of the gradient minima that separate the strongest step from a
        neighbouring step above / below it (a staircase) [m]; −inf / +inf when
        there is none.  The default fit window stops there (see :func:`fit_arrays`).
    edge_top, edge_bottom : numpy.ndarray
        Depths where the smoothed gradient, walking up / down from the peak, first
        falls below :data:`EDGE_FRACTION` of the peak's height above the background
        [m]: the outer edges of the thermocline, where the column fit starts its
        layers (``z_top``/``z_bottom`` are the half-height points, for the peak).
    """

    z_max: FloatArray
    g_max: FloatArray
    z_top: FloatArray
    z_bottom: FloatArray
    g_above: FloatArray
    g_below: FloatArray
    t0: FloatArray
    delta_t: FloatArray
    spacing: FloatArray
    noise: FloatArray
    z_anchor: FloatArray
    step_top: FloatArray
    step_bottom: FloatArray
    edge_top: FloatArray
    edge_bottom: FloatArray

    def take(self, rows: np.ndarray) -> Guess:
        """The guess of some casts only (``rows``: indices or a mask)."""
        return Guess(*(np.asarray(getattr(self, f))[rows] for f in Guess.__dataclass_fields__))


#: A neighbouring step of a staircase: its smoothed gradient rises above the
#: valley between it and the strongest step by this fraction of the strongest
#: step's height above the background (and by 4 noise levels of the gradient).
STEP_RISE = 0.2

#: Fraction of the gradient peak's height (above the background) at which
#: :attr:`Guess.edge_top`/``edge_bottom`` end the thermocline (the issue-13
#: definition of the metalimnion: where the binned gradient exceeds 10 % of its peak).
EDGE_FRACTION = 0.1


#: Percentile of a cast's level spacings that sets the guess grid of a cast whose
#: levels coarsen with depth (its median above :data:`COARSENING` times this one).
FINE_QUANTILE = 25.0
#: A cast's levels "coarsen with depth" when their median spacing exceeds this many
#: times the :data:`FINE_QUANTILE` percentile (``D2902269_009.nc``: 24.7 m against
#: 10.9 m; a binned cast or a 2 dbar Argo profile: a ratio of 1.0-1.02).
COARSENING = 2.0


def initial_guess(depth: ArrayLike, temperature: ArrayLike) -> Guess:
    """Robust starting values for the thermocline fit, vectorised across casts.

    The casts are resampled on a regular grid of their median level spacing (of
    the finer quarter of their spacings when the levels coarsen with depth);
    the gradient G = −dT/dz is a centred difference over two grid steps smoothed
    by a 1-2-1 filter (the binned gradient of thesis §4.2.1, fig. 4.7).  Its
    peak gives ``z_max``/``g_max``; walking up and down from the peak to where
    G falls to half way between the peak and the column's median gradient gives
    the thermocline top and bottom; the mean gradient above the top (the
    mixed-layer plateau) and below the bottom give the layer gradients.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(n_casts, n_levels)`` or ``(n_levels,)`` [m], [°C]; NaN = no data.

    Returns
    -------
    Guess
        Arrays of shape ``(n_casts,)`` (NaN for casts with fewer than 4 levels).

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import SigmoidProfile
    >>> z = np.arange(0, 60, 0.5)
    >>> g = initial_guess(z, SigmoidProfile(z0=20.0, h=2.0).temperature(z))
    >>> float(g.z_max[0])
    20.0
    """
    z = np.atleast_2d(as_float_array(depth, "depth"))
    t = np.atleast_2d(as_float_array(temperature, "temperature"))
    z = np.broadcast_to(z, t.shape)
    zs, ts, valid = sort_rows(z, t)
    return guess_sorted(zs, ts, valid.sum(axis=-1))


def smoothed_gradient(tq: FloatArray, dz: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Despiked temperature and its smoothed gradient on a regular grid (casts along axis 0).

    ``tq`` (n, q) [°C] on grids of spacing ``dz`` (n,) [m]: a 5-level running median
    (where its five levels are finite; spikes must not make the peak), then the
    centred difference ``G = −ΔT/(2Δz)`` [°C/m] smoothed 1-2-1 (the raw difference
    where a neighbour is missing).  Compiled (:data:`SMOOTH_LOOP`) when numba is
    available: the same operations in the same order, so the same bits.
    """
    if SMOOTH_LOOP is not None and tq.shape[-1] >= 3:
        out_t, out_g = np.empty(tq.shape), np.empty(tq.shape)
        SMOOTH_LOOP(np.ascontiguousarray(tq), dz, out_t, out_g)
        return out_t, out_g
    q = tq.shape[-1]
    if q >= 5:  # 5-level running median: spikes must not make the peak
        a, b, c, d, e = (tq[:, k : q - 4 + k] for k in range(5))
        f = np.maximum(np.minimum(a, b), np.minimum(c, d))
        g5 = np.minimum(np.maximum(a, b), np.maximum(c, d))
        core = np.maximum(np.minimum(e, f), np.minimum(np.maximum(e, f), g5))  # median of 5
        tq = np.concatenate(
            [tq[:, :2], np.where(np.isfinite(core), core, tq[:, 2:-2]), tq[:, -2:]], 1
        )
    g = np.full_like(tq, np.nan)
    g[:, 1:-1] = -(tq[:, 2:] - tq[:, :-2]) / (2 * dz[:, None])
    gs = np.full_like(g, np.nan)
    gs[:, 1:-1] = 0.25 * g[:, :-2] + 0.5 * g[:, 1:-1] + 0.25 * g[:, 2:]
    return tq, np.where(np.isfinite(gs), gs, g)


def _smooth_loop(tq, dz, out_t, out_g):
    """The loop of :func:`smoothed_gradient` (numba): one pass per cast, no temporaries."""
    n, q = tq.shape
    g = np.empty(q)
    for i in range(n):
        for k in range(q):
            out_t[i, k] = tq[i, k]
        for k in range(2, q - 2):
            a, b, c, d, e = tq[i, k - 2], tq[i, k - 1], tq[i, k], tq[i, k + 1], tq[i, k + 2]
            # numpy's minimum/maximum give NaN if a level is NaN: the level is kept
            if a == a and b == b and c == c and d == d and e == e:
                f = max(min(a, b), min(c, d))
                g5 = min(max(a, b), max(c, d))
                core = max(min(e, f), min(max(e, f), g5))
                if np.isfinite(core):
                    out_t[i, k] = core
        two = 2 * dz[i]
        g[0], g[q - 1] = np.nan, np.nan
        for k in range(1, q - 1):
            diff = -(out_t[i, k + 1] - out_t[i, k - 1])
            g[k] = diff / two if two != 0.0 else diff * np.inf
        out_g[i, 0], out_g[i, q - 1] = g[0], g[q - 1]
        for k in range(1, q - 1):
            v = 0.25 * g[k - 1] + 0.5 * g[k] + 0.25 * g[k + 1]
            out_g[i, k] = v if np.isfinite(v) else g[k]


#: The compiled loop of :func:`smoothed_gradient` (None without numba: the numpy path).
SMOOTH_LOOP = njit(_smooth_loop)


def guess_sorted(zs: FloatArray, ts: FloatArray, nvalid: np.ndarray) -> Guess:
    """:func:`initial_guess` of casts sorted by :func:`~ctdkit.thermocline.rows.sort_rows`."""
    n = zs.shape[0]
    dz_all = np.diff(zs, axis=-1)
    # a regular grid (the usual binned archive) needs neither a median spacing nor resampling
    regular = bool(
        n
        and dz_all.size
        and (dz_all[:, 0] > 0).all()
        and (np.abs(dz_all - dz_all[:, :1]) <= 1e-9 * dz_all[:, :1]).all()
    )
    if regular:
        dz = dz_all[:, 0].copy()
    else:
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # casts with < 2 levels: NaN
            steps = np.where(dz_all > 0, dz_all, np.nan)
            dz = np.nanmedian(steps, axis=-1) if n else np.zeros(0)
            # levels that coarsen with depth (an Argo profile: 1-10 m near the surface,
            # 25-50 m below): the median is the deep levels' spacing, too coarse for a
            # thermocline among the fine ones; the grid takes the finer quarter's
            # (only rows whose spacings vary that much can: the percentile sorts)
            uneven = (
                np.flatnonzero(
                    np.nanmax(steps, axis=-1, initial=0.0)
                    > COARSENING * np.nanmin(steps, axis=-1, initial=np.inf)
                )
                if n
                else np.zeros(0, dtype=int)
            )
            if uneven.size:
                fine = np.nanpercentile(steps[uneven], FINE_QUANTILE, axis=-1)
                dz[uneven] = np.where(dz[uneven] > COARSENING * fine, fine, dz[uneven])
    dz = np.where(np.isfinite(dz), dz, 1.0)
    zlo = zs[:, 0]
    zhi = np.take_along_axis(zs, np.maximum(nvalid - 1, 0)[:, None], axis=-1)[:, 0]
    # common number of grid steps: the longest cast
    with np.errstate(invalid="ignore"):
        nsteps = np.where(nvalid >= 4, np.floor((zhi - zlo) / dz), 0)
    q = int(np.nanmax(nsteps, initial=0)) + 1
    q = max(q, 3)
    zq = zlo[:, None] + dz[:, None] * np.arange(q)[None, :]
    if zs.shape == zq.shape and (regular or np.allclose(zs, zq, rtol=0, atol=1e-9)):
        tq = ts  # already on a regular grid
    else:
        tq = interp_rows(zq, zs, ts, nvalid)
    tq, gs = smoothed_gradient(tq, dz)
    ok = np.isfinite(gs).any(axis=-1)
    fill = np.where(np.isfinite(gs), gs, -np.inf)
    # which step of a staircase: the one holding the maximum of the 1 m-binned
    # gradient (:func:`thermocline_depth`); its peak is that of the smoothed gradient
    # over the step (robust to spikes): the levels around it above half the largest
    # smoothed gradient, or within a bin of it
    with np.errstate(invalid="ignore"):
        # background gradient: median over the column (levels without data count as 0)
        bg = np.median(np.where(np.isfinite(gs), gs, 0.0), axis=-1) if n else np.zeros(0)
    p, zpk = _step_peak(zq, tq, fill, bg, dz)
    rows = np.arange(n)
    gmax = np.where(ok, fill[rows, p], np.nan)

    def crossing(k: np.ndarray, side: int, thr: FloatArray) -> FloatArray:
        # linear interpolation of the threshold crossing between k and its neighbour
        kk = np.clip(k, 0, q - 1)
        kn = np.clip(kk - side, 0, q - 1)
        g0, g1 = gs[rows, kk], gs[rows, kn]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.clip((thr - g0) / (g1 - g0), 0.0, 1.0)
        w = np.where(np.isfinite(w), w, 0.0)
        return zq[rows, kk] - side * w * dz

    def edges(frac: float) -> tuple[np.ndarray, np.ndarray, FloatArray, FloatArray]:
        # first levels above / below the peak where G falls below the threshold
        with np.errstate(invalid="ignore"):
            thr = bg + frac * (gmax - bg)
            up, dn = _nearest(~(gs >= thr[:, None]), p)  # NaN counts as low
        top = np.where(up >= 0, crossing(up, -1, thr), zlo)
        bot = np.where(dn < q, crossing(dn, 1, thr), zhi)
        return up, dn, np.minimum(top, zmax - 0.5 * dz), np.maximum(bot, zmax + 0.5 * dz)

    zmax = zq[rows, p]
    up, dn, ztop, zbot = edges(0.5)
    _, _, etop, ebot = edges(EDGE_FRACTION)
    noise = (
        noise_level(ts, np.isfinite(ts).astype(np.float64))
        if ts.shape[-1] > 2
        else np.full(n, np.nan)
    )
    step_top, step_bottom = _step_edges(zq, gs, noise, up, dn, gmax, bg, dz)
    width = zbot - ztop
    with np.errstate(invalid="ignore"):
        above = np.isfinite(gs) & (zq < (ztop - 0.5 * width)[:, None])
        below = (
            np.isfinite(gs)
            & (zq > (zbot + 0.5 * width)[:, None])
            & (zq < (zbot + 2.5 * width)[:, None])
        )
    g0 = np.where(np.isfinite(gs), gs, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        ga = np.where(above.any(-1), (g0 * above).sum(-1) / above.sum(-1), 0.0)
        gb = np.where(below.any(-1), (g0 * below).sum(-1) / below.sum(-1), 0.0)
    ga = np.where(ga < gmax, ga, 0.0)
    gb = np.where(gb < gmax, gb, 0.0)
    tt = interp_rows(np.stack([ztop, zbot], axis=-1), zs, ts, nvalid)
    t0 = ts[:, 0] + ga * zlo
    bad = nvalid < 4
    nan = np.where(bad, np.nan, 0.0)
    return Guess(
        z_max=zmax + nan,
        g_max=gmax + nan,
        z_top=ztop + nan,
        z_bottom=zbot + nan,
        g_above=ga + nan,
        g_below=gb + nan,
        t0=t0 + nan,
        delta_t=tt[:, 0] - tt[:, 1] + nan,
        spacing=dz,
        noise=noise + nan,
        z_anchor=zpk + nan,
        step_top=step_top,
        step_bottom=step_bottom,
        edge_top=etop + nan,
        edge_bottom=ebot + nan,
    )


def _nearest(mask: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the nearest index above and below ``k`` where ``mask`` holds (−1 / q if none)."""
    q = mask.shape[-1]
    j = np.arange(q)[None, :]
    above = np.where(mask & (j < k[:, None]), j, -1).max(axis=-1, initial=-1)
    below = np.where(mask & (j > k[:, None]), j, q).min(axis=-1, initial=q)
    return above, below


def _step_peak(zq, tq, fill, bg, dz) -> tuple[np.ndarray, FloatArray]:
    """Grid index of the smoothed-gradient peak of the step holding the binned maximum."""
    n, q = fill.shape
    rows = np.arange(n)
    zpk, _ = thermocline_depth(zq, tq, spacing=1.0 if (dz < 1.0).any() else None)
    zpk = np.atleast_1d(zpk)
    ok = np.isfinite(zpk)
    k = np.argmin(np.abs(zq - np.where(ok, zpk, 0.0)[:, None]), axis=-1)
    top = np.max(fill, axis=-1, initial=-np.inf)
    with np.errstate(invalid="ignore"):
        high = fill >= (bg + 0.5 * (top - bg))[:, None]
    j = np.arange(q)[None, :]
    lo, hi = _nearest(~high, k)
    step = (j > lo[:, None]) & (j < hi[:, None]) & high[rows, k][:, None]
    near = np.abs(zq - zq[rows, k][:, None]) <= np.maximum(dz, 1.0)[:, None]
    p = np.argmax(np.where(step | near, fill, -np.inf), axis=-1)
    return np.where(ok, p, np.argmax(fill, axis=-1)), zpk


def _step_edges(zq, gs, noise, up, dn, gmax, bg, dz) -> tuple[FloatArray, FloatArray]:
    """Valleys of the smoothed gradient between the strongest step and its neighbours.

    Vectorised over casts: from three levels beyond the half-height crossings
    ``up``/``dn`` of the peak (the layer keeps at least three), the nearest
    level whose G stands :data:`STEP_RISE` of the peak's height (and four
    gradient noise levels) above the running minimum of G towards the peak is
    a neighbouring step; the depth of that minimum is the edge.  −inf/+inf where there is none.
    """
    n, q = gs.shape
    rows = np.arange(n)
    j = np.arange(q)[None, :]
    fin = np.isfinite(gs)
    # noise of the 1-2-1 smoothed centred difference: ~0.43 σ_T / Δz
    rise = np.maximum(STEP_RISE * (gmax - bg), 4 * 0.43 * np.nan_to_num(noise) / dz)
    out = []
    for side, start in ((-1, up), (1, dn)):
        # flip so that "away from the peak" is increasing j, starting at the crossing
        g_, f_ = (gs, fin) if side > 0 else (gs[:, ::-1], fin[:, ::-1])
        s0 = start if side > 0 else q - 1 - start
        # the layer keeps three levels or more; levels without a gradient take no part
        beyond = (j >= s0[:, None] + 3) & f_
        r = np.where(beyond, g_, np.inf)
        rmin = np.minimum.accumulate(r, axis=-1)
        with np.errstate(invalid="ignore"):
            step = beyond & (g_ - rmin >= rise[:, None])
        has = step.any(-1) & (s0 >= 0) & (s0 < q)
        k = np.where(has, np.argmax(step, axis=-1), 0)
        # the valley: where the running minimum was set, last time before k
        seg = np.where(beyond & (j <= k[:, None]), g_, np.inf)
        v = np.argmin(seg, axis=-1)
        v = v if side > 0 else q - 1 - v
        edge = np.where(has, zq[rows, np.clip(v, 0, q - 1)], side * np.inf)
        out.append(edge)
    return out[0], out[1]
