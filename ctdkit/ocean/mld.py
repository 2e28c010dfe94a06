r"""Mixed-layer depth by threshold criteria (de Boyer Montégut et al. 2004), numpy kernels.

References
----------
de Boyer Montégut, C., Madec, G., Fischer, A. S., Lazar, A. and Iudicone, D. (2004).
Mixed layer depth over the global ocean: an examination of profile data and a
profile-based climatology. *J. Geophys. Res.* 109, C12003.
https://doi.org/10.1029/2004JC002378
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_positive

__all__ = [
    "MixedLayerDepth",
    "REFERENCE_TOLERANCE",
    "mld_density",
    "mld_temperature",
    "mld_threshold",
]

#: Default distance below the reference depth the shallowest level may lie and still serve [m].
REFERENCE_TOLERANCE = 5.0


@dataclass(frozen=True)
class MixedLayerDepth:
    """Result of a threshold MLD.

    Attributes
    ----------
    depth : numpy.ndarray
        Mixed-layer depth [m]; NaN where the criterion is never met, or no level
        lies within the tolerance of the reference depth.
    reference_depth : numpy.ndarray
        Depth whose value served as the reference [m]: the reference depth
        itself (interpolated) or, when the first valid level is deeper, that
        level's depth.
    shallow_reference : numpy.ndarray
        True where the shallowest level was used instead of the reference depth.
    """

    depth: FloatArray
    reference_depth: FloatArray
    shallow_reference: np.ndarray


def _sorted_rows(z: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray, np.ndarray]:
    ok = np.isfinite(z) & np.isfinite(v)
    key = np.where(ok, z, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")
    zs = np.take_along_axis(np.where(ok, z, np.nan), order, -1)
    vs = np.take_along_axis(np.where(ok, v, np.nan), order, -1)
    return zs, vs, ok.sum(-1)


def mld_threshold(
    depth: ArrayLike,
    values: ArrayLike,
    *,
    threshold: float,
    reference_depth: float = 10.0,
    reference_tolerance: float = REFERENCE_TOLERANCE,
    absolute: bool = True,
) -> MixedLayerDepth:
    r"""Shallowest depth below the reference where ``values`` depart from it by ``threshold``.

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down], 1-D shared or the shape of ``values``.
    values : array_like
        The tracer (temperature [°C], σ0 [kg m-3]), shape ``(..., n_levels)``.
    threshold : float
        The departure Δ (same unit as ``values``).
    reference_depth : float, default 10.0
        z_ref [m]; the value there is interpolated between levels.
    reference_tolerance : float, default 5.0
        When the shallowest valid level lies below z_ref by at most this much
        [m], its value is the reference (``shallow_reference`` is True) instead
        of giving NaN.
    absolute : bool, default True
        Use :math:`|v - v_{ref}| \ge \Delta` (temperature); False uses
        :math:`v - v_{ref} \ge \Delta` (density increase).

    Returns
    -------
    MixedLayerDepth

    Notes
    -----
    The MLD is found where the departure reaches Δ, linearly interpolated
    between the last level (or the reference point) still within Δ and the
    first level beyond it (de Boyer Montégut et al. 2004, section 2.3).

    Examples
    --------
    >>> z = np.arange(12.0, 60.0, 4.0)  # the first level is 2 m below z_ref = 10 m
    >>> t = np.where(z < 30, 20.0, 20.0 - 0.1 * (z - 30))
    >>> res = mld_threshold(z, t, threshold=0.2)
    >>> float(res.depth), float(res.reference_depth), bool(res.shallow_reference)
    (32.0, 12.0, True)
    """
    thr = check_positive(threshold, "threshold")
    tol = check_positive(reference_tolerance, "reference_tolerance", allow_zero=True)
    zref = float(reference_depth)
    v = as_float_array(values, "values")
    if v.ndim == 0:
        raise ValueError("values must have a vertical axis (last); found a scalar")
    try:
        z = np.broadcast_to(as_float_array(depth, "depth"), v.shape)
    except ValueError:
        raise ValueError(
            f"depth must be 1-D with the length of the last axis of values or have its shape; "
            f"found {np.shape(depth)} and {v.shape}"
        ) from None
    shape, m = v.shape[:-1], v.shape[-1]
    zs, vs, nv = _sorted_rows(z.reshape(-1, m), v.reshape(-1, m))
    n = zs.shape[0]
    rows = np.arange(n)
    first = zs[:, 0]
    last = zs[rows, np.maximum(nv - 1, 0)]
    vref = np.full(n, np.nan)
    for_ref = (nv > 0) & (first <= zref) & (last >= zref)
    for i in np.flatnonzero(for_ref):
        vref[i] = np.interp(zref, zs[i, : nv[i]], vs[i, : nv[i]])
    shallow = (nv > 0) & (first > zref) & (first - zref <= tol)
    vref = np.where(shallow, vs[:, 0], vref)
    zused = np.where(shallow, first, zref)
    with np.errstate(invalid="ignore"):
        dev = vs - vref[:, None]
        dev = (np.abs(dev) if absolute else dev) - thr
        below = zs > zused[:, None]
        hit = below & (dev >= 0)
    has = hit.any(-1)
    k = np.argmax(hit, -1)
    kp = np.maximum(k - 1, 0)
    prev_is_level = below[rows, kp] & (k > 0)
    z0 = np.where(prev_is_level, zs[rows, kp], zused)
    d0 = np.where(prev_is_level, dev[rows, kp], -thr)
    z1, d1 = zs[rows, k], dev[rows, k]
    with np.errstate(invalid="ignore", divide="ignore"):
        mld = np.where(d1 > d0, z0 + (z1 - z0) * (-d0) / (d1 - d0), z1)
    mld = np.where(has & np.isfinite(vref), mld, np.nan)

    def shaped(a: np.ndarray) -> np.ndarray:
        return a.reshape(shape) if shape else np.asarray(a[0])

    return MixedLayerDepth(
        depth=shaped(mld),
        reference_depth=shaped(np.where(np.isfinite(vref), zused, np.nan)),
        shallow_reference=shaped(shallow),
    )


def mld_temperature(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    threshold: float = 0.2,
    reference_depth: float = 10.0,
    reference_tolerance: float = REFERENCE_TOLERANCE,
) -> MixedLayerDepth:
    """Temperature-threshold MLD: ΔT = ±0.2 °C from 10 m (de Boyer Montégut et al. 2004).

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down].
    temperature : array_like
        Temperature [°C] (potential or in-situ), shape ``(..., n_levels)``.
    threshold : float, default 0.2
        ΔT [°C].
    reference_depth : float, default 10.0
        z_ref [m].
    reference_tolerance : float, default 5.0
        How far below z_ref the shallowest level may be and serve [m]; see
        :func:`mld_threshold`.

    Returns
    -------
    MixedLayerDepth

    Notes
    -----
    Unlike :func:`ctdkit.mixed_layer_depth`, a cast whose first valid level is
    below 10 m (common on Argo floats) gets an MLD from its shallowest level
    when that is within ``reference_tolerance``; ``shallow_reference`` says so.

    Examples
    --------
    >>> z = np.arange(0.0, 50.0)
    >>> t = np.where(z < 20, 20.0, 20.0 - 0.1 * (z - 20))
    >>> float(mld_temperature(z, t).depth)
    22.0
    """
    return mld_threshold(
        depth,
        temperature,
        threshold=threshold,
        reference_depth=reference_depth,
        reference_tolerance=reference_tolerance,
        absolute=True,
    )


def mld_density(
    depth: ArrayLike,
    sigma0: ArrayLike,
    *,
    threshold: float = 0.03,
    reference_depth: float = 10.0,
    reference_tolerance: float = REFERENCE_TOLERANCE,
) -> MixedLayerDepth:
    """Density-threshold MLD: Δσ0 = 0.03 kg m-3 from 10 m (de Boyer Montégut et al. 2004).

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down].
    sigma0 : array_like
        Potential density anomaly σ0 [kg m-3] (:func:`ctdkit.ocean.sigma0`).
    threshold : float, default 0.03
        Δσ0 [kg m-3]; the density must *increase* by it.
    reference_depth : float, default 10.0
        z_ref [m].
    reference_tolerance : float, default 5.0
        See :func:`mld_threshold` [m].

    Returns
    -------
    MixedLayerDepth

    Examples
    --------
    >>> z = np.arange(0.0, 100.0, 5.0)
    >>> s = np.where(z <= 40, 25.0, 25.0 + 0.01 * (z - 40))
    >>> float(mld_density(z, s).depth)
    43.0
    """
    return mld_threshold(
        depth,
        sigma0,
        threshold=threshold,
        reference_depth=reference_depth,
        reference_tolerance=reference_tolerance,
        absolute=False,
    )
