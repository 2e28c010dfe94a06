r"""Lake physics descriptors at rLakeAnalyzer parity (numpy kernels).

Ports of rLakeAnalyzer's ``water.density``, ``thermo.depth``, ``meta.depths``,
``schmidt.stability``, ``center.buoyancy`` and ``buoyancy.freq`` (Read et al.
2011; GLEON/rLakeAnalyzer), vectorised over profiles.  Every function takes
``depth`` and ``temperature`` with the vertical axis last (``depth`` may be 1-D
and shared, as for a thermistor chain); NaN levels are dropped per profile, as
rLakeAnalyzer's ``ts.*`` functions do with ``na.rm = TRUE``, and profiles with
the same valid levels are computed together.

References
----------
Read, J. S., Hamilton, D. P., Jones, I. D., Muraoka, K., Winslow, L. A.,
Kroiss, R., Wu, C. H. and Gaiser, E. (2011). Derivation of lake mixing and
stratification indices from high-resolution lake buoy data. *Environmental
Modelling & Software* 26, 1325–1336. https://doi.org/10.1016/j.envsoft.2011.05.006

Martin, J. L. and McCutcheon, S. C. (1999). *Hydrodynamics and Transport for
Water Quality Modeling*. Lewis Publishers, Boca Raton.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_positive

__all__ = [
    "GRAVITY",
    "MetalimnionDepths",
    "buoyancy_frequency",
    "center_buoyancy",
    "metalimnion_depths",
    "schmidt_stability",
    "thermocline_depth",
    "thermocline_index",
    "water_density",
]

#: Gravitational acceleration rLakeAnalyzer uses [m s-2].
GRAVITY = 9.81
#: Layer thickness of rLakeAnalyzer's Schmidt-stability integral [m].
SCHMIDT_DZ = 0.1
#: Fraction of the strongest density gradient a seasonal peak must reach (``dRhoPerc``).
PEAK_FRACTION = 0.15


def water_density(temperature: ArrayLike) -> FloatArray:
    r"""Density of fresh water, rLakeAnalyzer's ``water.density`` (Martin & McCutcheon 1999).

    Parameters
    ----------
    temperature : array_like
        Water temperature [°C].

    Returns
    -------
    numpy.ndarray
        Density [kg m-3], same shape.

    Notes
    -----
    .. math:: \rho = 1000\left(1 - \frac{(T + 288.9414)(T - 3.9863)^2}
              {508929.2\,(T + 68.12963)}\right)

    rLakeAnalyzer uses this equation whenever every salinity is below 0.5 (its
    default ``sal = 0``).  For TEOS-10 fresh water see
    :func:`ctdkit.ocean.freshwater_density`: this equation is 0.023–0.028 kg m-3
    denser over 0–30 °C, an almost constant offset that leaves density
    gradients (thermocline, N², metalimnion) unchanged to < 0.1 %.

    Examples
    --------
    >>> round(float(water_density(4.0)), 4)
    1000.0
    >>> round(float(water_density(20.0)), 3)
    998.234
    """
    t = as_float_array(temperature, "temperature")
    return 1000.0 * (1.0 - (t + 288.9414) * (t - 3.9863) ** 2 / (508929.2 * (t + 68.12963)))


# ---------------------------------------------------------------- profile grouping


def _rows(depth: ArrayLike, temperature: ArrayLike) -> tuple[FloatArray, FloatArray, tuple]:
    t = as_float_array(temperature, "temperature")
    z = as_float_array(depth, "depth")
    if t.ndim == 0:
        raise ValueError("temperature must have a vertical axis (last); found a scalar")
    try:
        z = np.broadcast_to(z, t.shape)
    except ValueError:
        raise ValueError(
            f"depth must be 1-D with the length of temperature's last axis or have its shape; "
            f"found depth {np.shape(depth)} and temperature {t.shape}"
        ) from None
    shape = t.shape[:-1]
    m = t.shape[-1]
    return z.reshape(-1, m), t.reshape(-1, m), shape


def _by_levels(
    depth: ArrayLike,
    temperature: ArrayLike,
    kernel: Callable[[FloatArray, FloatArray], dict[str, FloatArray]],
) -> dict[str, FloatArray]:
    """Apply ``kernel(z, t)`` to groups of profiles with the same valid levels.

    Inside a group the NaN levels are removed and each row is sorted by depth,
    so ``kernel`` sees complete ``(n, m)`` arrays.  Outputs are per-profile
    arrays reshaped to the leading shape of ``temperature``.
    """
    z2, t2, shape = _rows(depth, temperature)
    valid = np.isfinite(z2) & np.isfinite(t2)
    if valid.shape[0] and np.all(valid == valid[:1]):  # a chain without gaps: one group
        patterns, inverse = valid[:1], np.zeros(valid.shape[0], dtype=int)
    else:
        patterns, inverse = np.unique(valid, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
    out: dict[str, FloatArray] = {}
    for g, pattern in enumerate(patterns):
        rows = np.flatnonzero(inverse == g)
        if not pattern.any():  # no valid level: NaN (the kernel runs once for the keys)
            empty = np.full((rows.size, 1), np.nan)
            for key in kernel(empty, empty):
                out.setdefault(key, np.full(t2.shape[0], np.nan))[rows] = np.nan
            continue
        zz = z2[np.ix_(rows, pattern)]
        tt = t2[np.ix_(rows, pattern)]
        if np.any(np.diff(zz, axis=-1) < 0):
            order = np.argsort(zz, axis=-1, kind="stable")
            zz = np.take_along_axis(zz, order, -1)
            tt = np.take_along_axis(tt, order, -1)
        if zz.shape[1] > 1 and np.any(np.diff(zz, axis=-1) == 0):
            raise ValueError(
                "depths must be unique within a profile (rLakeAnalyzer's rule); "
                "bin a raw cast first (ctdkit.bin_average)"
            )
        res = kernel(zz, tt)
        for key, val in res.items():
            if key not in out:
                out[key] = np.full(t2.shape[0], np.nan)
            out[key][rows] = val
    return {k: v.reshape(shape) if shape else np.asarray(v[0]) for k, v in out.items()}


# ---------------------------------------------------------------- thermocline


def _interp_peak(z: FloatArray, d: FloatArray, k: np.ndarray) -> FloatArray:
    """Sub-sensor peak of rLakeAnalyzer: slopes either side of gradient ``k`` weight the depths."""
    n, nd = d.shape
    rows = np.arange(n)
    mid = 0.5 * (z[rows, k] + z[rows, k + 1])
    if nd < 3:  # three levels: no gradient has a neighbour on both sides (R's guard)
        return mid
    inside = (k > 0) & (k < nd - 1)
    kk = np.clip(k, 1, max(nd - 2, 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        sdn = -(z[rows, kk + 1] - z[rows, kk]) / (d[rows, kk + 1] - d[rows, kk])
        sup = (z[rows, kk] - z[rows, kk - 1]) / (d[rows, kk] - d[rows, kk - 1])
        interp = z[rows, kk + 1] * (sdn / (sdn + sup)) + z[rows, kk] * (sup / (sdn + sup))
    ok = inside & ~np.isinf(sup) & ~np.isinf(sdn)
    return np.where(ok, interp, mid)


def _thermo(
    z: FloatArray, t: FloatArray, min_slope: float, mixed_cutoff: float
) -> dict[str, FloatArray]:
    n, m = t.shape
    nan = np.full(n, np.nan)
    if m < 3:
        return {"depth": nan, "seasonal": nan, "index": nan, "seasonal_index": nan}
    rho = water_density(t)
    d = np.diff(rho, axis=-1) / np.diff(z, axis=-1)
    rows = np.arange(n)
    k = np.argmax(d, axis=-1)
    dmax = d[rows, k]
    thermo = _interp_peak(z, d, k)
    # findPeaks: R's ``for(i in 2:varL-1)`` runs i = 1 … varL-1 (1-based)
    cut = np.maximum(PEAK_FRACTION * dmax, min_slope)
    peak = np.zeros_like(d, dtype=bool)
    peak[:, 1:-1] = (d[:, 1:-1] > d[:, :-2]) & (d[:, 1:-1] >= d[:, 2:])
    peak[:, 1:-1] &= d[:, 1:-1] > cut[:, None]
    peak[:, 0] = (d[:, 1] > d[:, 0]) & (d[:, 1] > cut)  # i = 1: window d[1:2], value d[2]
    has = peak.any(-1)
    last = d.shape[1] - 1 - np.argmax(peak[:, ::-1], axis=-1)
    deeper = has & (last > k + 1)
    sk = np.where(deeper, last, k)
    seasonal = np.where(deeper, _interp_peak(z, d, np.where(deeper, last, k)), thermo)
    back = seasonal < thermo
    seasonal = np.where(back, thermo, seasonal)
    sk = np.where(back, k, sk)
    mixed = (t.max(-1) - t.min(-1)) < mixed_cutoff
    return {
        "depth": np.where(mixed, np.nan, thermo),
        "seasonal": np.where(mixed, np.nan, seasonal),
        "index": np.where(mixed, np.nan, k.astype(float)),
        "seasonal_index": np.where(mixed, np.nan, sk.astype(float)),
    }


def _thermo_kwargs(min_slope: float, mixed_cutoff: float) -> tuple[float, float]:
    return (
        check_positive(min_slope, "min_slope", allow_zero=True),
        check_positive(mixed_cutoff, "mixed_cutoff", allow_zero=True),
    )


def thermocline_depth(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    seasonal: bool = True,
    mixed_cutoff: float = 1.0,
    min_slope: float = 0.1,
) -> FloatArray:
    r"""Density-based thermocline depth, rLakeAnalyzer's ``thermo.depth``.

    Parameters
    ----------
    depth : array_like
        Sensor depths [m, positive down], shape ``(n_levels,)`` or that of
        ``temperature``.
    temperature : array_like
        Water temperature [°C], shape ``(..., n_levels)``.
    seasonal : bool, default True
        Return the seasonal thermocline (the deepest distinct density-gradient
        peak) instead of the strongest gradient.
    mixed_cutoff : float, default 1.0
        A profile whose temperature range is below this is mixed: NaN [°C].
    min_slope : float, default 0.1
        ``Smin``: least density gradient a seasonal peak must exceed [kg m-3 m-1].

    Returns
    -------
    numpy.ndarray
        Thermocline depth [m], shape ``(...)``; NaN for a mixed profile or one
        with fewer than 3 valid levels.

    Notes
    -----
    The density ρ(T) of :func:`water_density` is differenced between levels,
    :math:`\rho'_i = (\rho_{i+1}-\rho_i)/(z_{i+1}-z_i)`.  The thermocline is at
    the maximum :math:`\rho'_k`, placed between the two sensors by the slopes
    either side (rLakeAnalyzer's sub-sensor interpolation):
    :math:`z = z_{k+1} S_{dn}/(S_{dn}+S_{up}) + z_k S_{up}/(S_{dn}+S_{up})` with
    :math:`S_{dn} = -\Delta z_k/(\rho'_{k+1}-\rho'_k)` and
    :math:`S_{up} = \Delta z_{k-1}/(\rho'_k-\rho'_{k-1})`.  The seasonal
    thermocline is the deepest local peak of ρ' above
    :math:`\max(0.15\,\rho'_k, S_{min})`, if more than one gradient below
    :math:`k` (Read et al. 2011).  The temperature-gradient thermocline stays
    :func:`ctdkit.thermocline_depth`.

    References
    ----------
    Read, J. S. et al. (2011). *Environ. Model. Softw.* 26, 1325–1336.
    https://doi.org/10.1016/j.envsoft.2011.05.006

    Examples
    --------
    rLakeAnalyzer's documentation profile:

    >>> wtr = [22.51, 22.42, 22.4, 22.4, 22.4, 22.36, 22.3, 22.21, 22.11, 21.23, 16.42,
    ...        15.15, 14.24, 13.35, 10.94, 10.43, 10.36, 9.94, 9.45, 9.1, 8.91, 8.58, 8.43]
    >>> z = [0, 0.5, 1, 1.5, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
    >>> round(float(thermocline_depth(z, wtr, seasonal=False)), 6)
    7.502121
    """
    slope, cutoff = _thermo_kwargs(min_slope, mixed_cutoff)
    out = _by_levels(depth, temperature, lambda z, t: _thermo(z, t, slope, cutoff))
    return out["seasonal" if seasonal else "depth"]


def thermocline_index(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    seasonal: bool = True,
    mixed_cutoff: float = 1.0,
    min_slope: float = 0.1,
) -> FloatArray:
    """Index of the density gradient at the thermocline (``thermo.depth(index = TRUE)``, 0-based).

    The index counts the gradients between consecutive *valid* levels, sorted by
    depth; NaN where :func:`thermocline_depth` is NaN.  Parameters as
    :func:`thermocline_depth`.

    Returns
    -------
    numpy.ndarray
        Float array of indices (NaN for mixed profiles), shape ``(...)``.

    Examples
    --------
    >>> float(thermocline_index([0, 1, 2, 3], [20.0, 19.0, 12.0, 11.0]))
    1.0
    """
    slope, cutoff = _thermo_kwargs(min_slope, mixed_cutoff)
    out = _by_levels(depth, temperature, lambda z, t: _thermo(z, t, slope, cutoff))
    return out["seasonal_index" if seasonal else "index"]


# ---------------------------------------------------------------- metalimnion


@dataclass(frozen=True)
class MetalimnionDepths:
    """Top and bottom of the metalimnion [m], each of the profiles' leading shape."""

    top: FloatArray
    bottom: FloatArray


def _approx_at(x: FloatArray, y: FloatArray, seg: np.ndarray, xout: float) -> FloatArray:
    """R ``approx(x[seg], y[seg], xout)`` row-wise (ties by mean, NA outside the range)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        below = seg & (x <= xout)
        above = seg & (x >= xout)
        lo = np.where(below, x, -np.inf).max(-1)
        hi = np.where(above, x, np.inf).min(-1)
        at_lo = below & (x == lo[:, None])
        at_hi = above & (x == hi[:, None])
        ylo = np.where(at_lo, y, 0.0).sum(-1) / at_lo.sum(-1)
        yhi = np.where(at_hi, y, 0.0).sum(-1) / at_hi.sum(-1)
        frac = np.where(hi > lo, (xout - lo) / (hi - lo), 0.0)
        val = ylo + frac * (yhi - ylo)
    return np.where(np.isfinite(lo) & np.isfinite(hi), val, np.nan)


def _meta(
    z: FloatArray, t: FloatArray, slope: float, seasonal: bool, mixed_cutoff: float
) -> dict[str, FloatArray]:
    n, m = t.shape
    if m < 3:
        return {"top": z[:, -1].copy(), "bottom": z[:, -1].copy()}
    thermo = _thermo(z, t, 0.1, mixed_cutoff)["seasonal" if seasonal else "depth"]
    rho = water_density(t)
    d = np.diff(rho, axis=-1) / np.diff(z, axis=-1)
    mids = 0.5 * (z[:, :-1] + z[:, 1:])
    nm = m - 1
    rows = np.arange(n)
    # sort.int(unique(c(Tdepth, thermoD))): the thermocline joins the midpoints
    th = np.where(np.isfinite(thermo), thermo, mids[:, 0])
    pos = (mids < th[:, None]).sum(-1)  # searchsorted(..., side="left") row-wise
    posc = np.minimum(pos, nm - 1)
    dup = mids[rows, posc] == th
    cols = np.arange(nm + 1)
    src = np.clip(np.where(cols[None, :] < pos[:, None], cols, cols - 1), 0, nm - 1)
    at = cols[None, :] == pos[:, None]
    sd = np.where(at, th[:, None], mids[rows[:, None], src])
    # approx(Tdepth, drho_dz, sortDepth): the midpoints keep their gradients
    lo, hi = np.clip(pos - 1, 0, nm - 1), posc
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(hi > lo, (th - mids[rows, lo]) / (mids[rows, hi] - mids[rows, lo]), 0.0)
    inside = (pos > 0) & (pos < nm)
    dth = np.where(inside, d[rows, lo] + w * (d[rows, hi] - d[rows, lo]), np.nan)
    dd = np.where(at, dth[:, None], d[rows[:, None], src])
    pad = np.full((n, 1), np.nan)
    sd = np.where(dup[:, None], np.concatenate([mids, pad], -1), sd)
    dd = np.where(dup[:, None], np.concatenate([d, pad], -1), dd)
    length = np.where(dup, nm, nm + 1)
    # unique() drops the thermocline when it is a midpoint: which(sortDepth == thermoD)
    ti = np.where(dup, posc, pos)
    idx = cols[None, :]
    inrow = idx < length[:, None]
    dti = dd[rows, ti]
    steep = np.isfinite(dti) & (dti > slope)
    with np.errstate(invalid="ignore"):
        flat = inrow & (dd < slope)
    # bottom: first level at or below the thermocline with a gradient under the slope
    down = flat & (idx >= ti[:, None])
    found = down.any(-1)
    ib = np.where(found, np.argmax(down, -1), length - 1)
    bottom = np.where(found, sd[rows, np.minimum(ib, nm)], z[:, -1])
    seg = inrow & (idx >= ti[:, None]) & (idx <= ib[:, None])
    use = (ib - ti >= 1) & steep
    bottom = np.where(use, _approx_at(dd, sd, seg, slope), bottom)
    bottom = np.where(np.isnan(bottom), z[rows, np.minimum(length - 1, m - 1)], bottom)
    # top: first level at or above the thermocline, walking up, under the slope
    up = flat & (idx <= ti[:, None])
    found = up.any(-1)
    it = np.where(found, nm - np.argmax(up[:, ::-1], -1), 0)
    top = np.where(found, sd[rows, np.minimum(it, nm)], z[:, 0])
    seg = inrow & (idx >= it[:, None]) & (idx <= ti[:, None])
    use = (ti - it >= 1) & steep
    top = np.where(use, _approx_at(dd, sd, seg, slope), top)
    top = np.where(np.isnan(top), z[rows, np.minimum(it, m - 1)], top)
    mixed = np.isnan(thermo)
    return {"top": np.where(mixed, np.nan, top), "bottom": np.where(mixed, np.nan, bottom)}


def metalimnion_depths(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    slope: float = 0.1,
    seasonal: bool = True,
    mixed_cutoff: float = 1.0,
) -> MetalimnionDepths:
    r"""Top and bottom of the metalimnion, rLakeAnalyzer's ``meta.depths``.

    Parameters
    ----------
    depth, temperature : array_like
        As :func:`thermocline_depth` [m], [°C].
    slope : float, default 0.1
        Density gradient that bounds the metalimnion [kg m-3 m-1].
    seasonal : bool, default True
        Start from the seasonal thermocline (else the strongest gradient).
    mixed_cutoff : float, default 1.0
        Temperature range under which a profile is mixed (NaN) [°C].

    Returns
    -------
    MetalimnionDepths
        ``top`` and ``bottom`` [m]; NaN where the thermocline is NaN; the
        shallowest / deepest sensor where no level is under ``slope``.

    Notes
    -----
    The density gradients at the sensor midpoints are interpolated onto the
    midpoints plus the thermocline depth.  From the thermocline the search
    walks down (up) to the first gradient below ``slope``; when that is more
    step away or more and the thermocline gradient exceeds ``slope``, the
    depth where the gradient equals ``slope`` is interpolated (R's
    ``approx``, ties averaged).  rLakeAnalyzer's rules are kept as they are:
    where no gradient is under ``slope`` the interpolation finds no crossing
    and the shallowest (deepest) sensor is returned (Read et al. 2011;
    Wetzel 2001).

    References
    ----------
    Read, J. S. et al. (2011). *Environ. Model. Softw.* 26, 1325–1336.
    https://doi.org/10.1016/j.envsoft.2011.05.006

    Examples
    --------
    >>> wtr = [22.51, 22.42, 22.4, 22.4, 22.4, 22.36, 22.3, 22.21, 22.11, 21.23, 16.42,
    ...        15.15, 14.24, 13.35, 10.94, 10.43, 10.36, 9.94, 9.45, 9.1, 8.91, 8.58, 8.43]
    >>> z = [0, 0.5, 1, 1.5, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
    >>> md = metalimnion_depths(z, wtr, seasonal=False)
    >>> round(float(md.top), 3), round(float(md.bottom), 3)
    (5.944, 11.091)
    """
    slope = check_positive(slope, "slope")
    cutoff = check_positive(mixed_cutoff, "mixed_cutoff", allow_zero=True)
    out = _by_levels(depth, temperature, lambda z, t: _meta(z, t, slope, seasonal, cutoff))
    return MetalimnionDepths(top=out["top"], bottom=out["bottom"])


# ---------------------------------------------------------------- buoyancy


def buoyancy_frequency(depth: ArrayLike, temperature: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Squared buoyancy frequency between sensors, rLakeAnalyzer's ``buoyancy.freq``.

    Parameters
    ----------
    depth : array_like
        Depths [m, positive down], 1-D shared or the shape of ``temperature``.
    temperature : array_like
        Water temperature [°C], shape ``(..., n_levels)``.

    Returns
    -------
    n2 : numpy.ndarray
        :math:`N^2` [s-2], shape ``(..., n_levels - 1)``.
    depth_mid : numpy.ndarray
        Midpoint depths of the intervals [m], same shape.

    Notes
    -----
    :math:`N^2_i = \frac{g}{\rho_i}\frac{\rho_{i+1}-\rho_i}{z_{i+1}-z_i}` with
    g = 9.81 m s-2 and ρ of :func:`water_density` (Read et al. 2011).  Levels are
    taken as given (a NaN makes its neighbouring intervals NaN).

    Examples
    --------
    >>> n2, zm = buoyancy_frequency([0.0, 1.0, 2.0], [20.0, 20.0, 10.0])
    >>> zm.tolist(), bool(n2[0] == 0) and bool(n2[1] > 0)
    ([0.5, 1.5], True)
    """
    z2, t2, shape = _rows(depth, temperature)
    rho = water_density(t2)
    with np.errstate(invalid="ignore", divide="ignore"):
        n2 = GRAVITY / rho[:, :-1] * np.diff(rho, axis=-1) / np.diff(z2, axis=-1)
    zm = 0.5 * (z2[:, 1:] + z2[:, :-1])
    new = (*shape, t2.shape[-1] - 1)
    return n2.reshape(new), zm.reshape(new)


def _center(z: FloatArray, t: FloatArray) -> dict[str, FloatArray]:
    n = t.shape[0]
    if t.shape[1] < 2:
        return {"center": np.full(n, np.nan), "n2max": np.full(n, np.nan)}
    rho = water_density(t)
    dz = np.diff(z, axis=-1)
    n2 = GRAVITY / rho[:, :-1] * np.diff(rho, axis=-1) / dz
    area = np.maximum(dz * n2, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        cb = (0.5 * (z[:, 1:] + z[:, :-1]) * area).sum(-1) / area.sum(-1)
    return {"center": np.where(np.isinf(cb), np.nan, cb), "n2max": n2.max(-1)}


def center_buoyancy(depth: ArrayLike, temperature: ArrayLike) -> FloatArray:
    r"""Centre of buoyancy, rLakeAnalyzer's ``center.buoyancy``.

    Parameters
    ----------
    depth, temperature : array_like
        As :func:`thermocline_depth` [m], [°C].

    Returns
    -------
    numpy.ndarray
        Depth of the N²-weighted centre of the water column [m]; NaN when no
        interval is stable.

    Notes
    -----
    :math:`z_c = \sum_i \bar z_i\, \max(N^2_i, 0)\,\Delta z_i /
    \sum_i \max(N^2_i, 0)\,\Delta z_i` over the sensor intervals, N² of
    :func:`buoyancy_frequency` (Read et al. 2011; Imberger & Patterson 1990).

    Examples
    --------
    >>> float(center_buoyancy([0.0, 1.0, 2.0, 3.0], [20.0, 20.0, 10.0, 10.0]))
    1.5
    """
    return _by_levels(depth, temperature, _center)["center"]


def max_buoyancy_frequency(depth: ArrayLike, temperature: ArrayLike) -> FloatArray:
    """Largest N² of each profile (``max(buoyancy.freq(wtr, depths))``) [s-2].

    NaN levels are dropped first.  Parameters as :func:`thermocline_depth`.

    Returns
    -------
    numpy.ndarray
        Maximum N² [s-2], shape ``(...)``.

    Examples
    --------
    >>> float(max_buoyancy_frequency([0.0, 1.0], [4.0, 4.0]))
    0.0
    """
    return _by_levels(depth, temperature, _center)["n2max"]


# ---------------------------------------------------------------- Schmidt stability


def _r_seq(start: float, stop: float, by: float) -> FloatArray:
    """R's ``seq(start, stop, by = by)``."""
    n = int(np.floor((stop - start) / by + 1e-10))
    return start + np.arange(n + 1, dtype=np.float64) * by


def _schmidt_rows(
    z: FloatArray, t: FloatArray, bth_depth: FloatArray, bth_area: FloatArray
) -> FloatArray:
    """Schmidt stability of rows sharing the depths ``z[0]`` (rLakeAnalyzer's steps)."""
    depths = z[0].copy()
    wtr = t.copy()
    bd, ba = bth_depth.copy(), bth_area.copy()
    if bd.min() < 0:
        keep = bd >= 0
        dep = bd[keep] if np.any(bd == 0) else np.concatenate([[0.0], bd[keep]])
        ba = np.interp(dep, bd, ba)
        bd = dep
    if bd.max() > depths[-1]:
        wtr = np.concatenate([wtr, wtr[:, -1:]], -1)
        depths = np.concatenate([depths, [bd.max()]])
    elif bd.max() < depths[-1]:
        bd = np.concatenate([bd, [depths[-1]]])
        ba = np.concatenate([ba, [0.0]])
    if bd.min() < depths[0]:
        wtr = np.concatenate([wtr[:, :1], wtr], -1)
        depths = np.concatenate([[bd.min()], depths])
    a0 = ba[0]  # bthA[which.min(depths)]: the first area of the (extended) hypsography
    if a0 == 0:
        raise ValueError("bathymetry: the surface area (first area) is zero; check the .bth file")
    rho = water_density(wtr)
    layer = _r_seq(depths.min(), depths.max(), SCHMIDT_DZ)
    k = np.clip(np.searchsorted(depths, layer, side="right") - 1, 0, depths.size - 2)
    w = (layer - depths[k]) / (depths[k + 1] - depths[k])
    rho_l = rho[:, k] * (1 - w) + rho[:, k + 1] * w
    area = np.interp(layer, bd, ba, left=np.nan, right=np.nan)
    zcv = (layer * area).sum() / area.sum()
    return (rho_l * ((layer - zcv) * area)).sum(-1) * SCHMIDT_DZ * GRAVITY / a0


def schmidt_stability(
    depth: ArrayLike,
    temperature: ArrayLike,
    bathymetry_depth: ArrayLike,
    bathymetry_area: ArrayLike,
) -> FloatArray:
    r"""Schmidt stability, rLakeAnalyzer's ``schmidt.stability`` (fresh water).

    Parameters
    ----------
    depth, temperature : array_like
        As :func:`thermocline_depth` [m], [°C].
    bathymetry_depth : array_like
        Hypsographic depths [m, positive down], increasing (a ``.bth`` file; see
        :func:`ctdkit.lake.read_bth`).
    bathymetry_area : array_like
        Lake area at each depth [m2].

    Returns
    -------
    numpy.ndarray
        Schmidt stability [J m-2], shape ``(...)``.

    Notes
    -----
    .. math:: S_t = \frac{g}{A_0}\int_0^{z_m} (z - z_v)\,\rho(z)\,A(z)\,dz,
              \qquad z_v = \frac{\int z A\,dz}{\int A\,dz}

    evaluated as rLakeAnalyzer does: the profile is extended to the lake bottom
    (and to the surface) with its end temperatures, density and area are
    interpolated linearly on 0.1 m layers, g = 9.81 m s-2, ρ of
    :func:`water_density` (Idso 1973; Read et al. 2011).

    References
    ----------
    Idso, S. B. (1973). On the concept of lake stability. *Limnol. Oceanogr.*
    18, 681–683.  Read, J. S. et al. (2011), see :mod:`ctdkit.lake`.

    Examples
    --------
    >>> st = schmidt_stability([0, 1, 2, 3, 4], [24, 24, 18, 12, 10], [0, 2, 4], [100.0, 60.0, 0.0])
    >>> round(float(st), 2)
    16.24
    """
    bd = as_float_array(bathymetry_depth, "bathymetry_depth", ndim=1, min_size=2)
    ba = as_float_array(bathymetry_area, "bathymetry_area", ndim=1, min_size=2)
    if bd.shape != ba.shape:
        raise ValueError(
            f"bathymetry_depth and bathymetry_area must have the same length; "
            f"found {bd.size} and {ba.size}"
        )
    if np.any(np.diff(bd) <= 0) or not np.all(np.isfinite(bd) & np.isfinite(ba)):
        raise ValueError("bathymetry_depth must be finite and strictly increasing")

    def kernel(z: FloatArray, t: FloatArray) -> dict[str, FloatArray]:
        if t.shape[1] < 1:
            return {"st": np.full(t.shape[0], np.nan)}
        if t.shape[1] == 1:  # one sensor: a uniform column has no stability
            return {"st": np.zeros(t.shape[0])}
        same = np.all(z == z[:1], axis=0).all()
        if same:
            return {"st": _schmidt_rows(z, t, bd, ba)}
        return {
            "st": np.array(
                [_schmidt_rows(z[i : i + 1], t[i : i + 1], bd, ba)[0] for i in range(len(t))]
            )
        }

    return _by_levels(depth, temperature, kernel)["st"]
