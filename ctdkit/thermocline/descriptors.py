"""Classical thermocline descriptors: threshold mixed-layer depth and binned-gradient maximum."""

from __future__ import annotations

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_positive
from ctdkit.thermocline.rows import interp_rows, sort_rows

__all__ = ["mixed_layer_depth", "thermocline_depth"]


def mixed_layer_depth(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    threshold: float = 0.2,
    reference_depth: float = 10.0,
) -> FloatArray:
    r"""Mixed-layer depth by a temperature threshold (de Boyer Montégut et al. 2004).

    The MLD is the shallowest depth below ``reference_depth`` where
    :math:`|T(z) - T(z_{ref})| = \Delta T`, linearly interpolated between levels,
    with :math:`\Delta T = 0.2` °C and :math:`z_{ref} = 10` m as in de Boyer
    Montégut et al. (2004).  T(z_ref) is interpolated.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(..., n_levels)`` (``depth`` may be 1-D and shared) [m], [°C].
    threshold : float, default 0.2
        ΔT [°C].
    reference_depth : float, default 10.0
        z_ref [m].

    Returns
    -------
    numpy.ndarray
        MLD [m], shape ``(...)``; NaN when the cast does not reach z_ref or never
        departs from T(z_ref) by ΔT.

    References
    ----------
    de Boyer Montégut, C., Madec, G., Fischer, A. S., Lazar, A. and Iudicone, D.
    (2004). Mixed layer depth over the global ocean: an examination of profile
    data and a profile-based climatology. *J. Geophys. Res.* 109, C12003.
    https://doi.org/10.1029/2004JC002378

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 50.0)
    >>> t = np.where(z < 20, 20.0, 20.0 - 0.1 * (z - 20))
    >>> float(mixed_layer_depth(z, t))
    22.0
    """
    threshold = check_positive(threshold, "threshold")
    t = as_float_array(temperature, "temperature")
    shape = t.shape[:-1]
    t2 = np.atleast_2d(t).reshape(-1, t.shape[-1])
    z2 = np.broadcast_to(as_float_array(depth, "depth"), t.shape).reshape(t2.shape)
    zs, ts, valid = sort_rows(z2, t2)
    nv = valid.sum(-1)
    tref = interp_rows(np.full((t2.shape[0], 1), float(reference_depth)), zs, ts, nv)[:, 0]
    with np.errstate(invalid="ignore"):
        dev = np.abs(ts - tref[:, None]) - threshold
        hit = (dev >= 0) & (zs > reference_depth)
    k = np.where(hit.any(-1), np.argmax(hit, axis=-1), -1)
    rows = np.arange(t2.shape[0])
    kk = np.maximum(k, 1)
    z1, z0 = zs[rows, kk], zs[rows, kk - 1]
    d1, d0 = dev[rows, kk], dev[rows, kk - 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(z0 >= reference_depth, -d0 / (d1 - d0), np.nan)
        zref_side = reference_depth + (z1 - reference_depth) * (
            (threshold - 0) / np.maximum(np.abs(ts[rows, kk] - tref), 1e-300)
        )
    out = np.where(z0 >= reference_depth, z0 + frac * (z1 - z0), zref_side)
    out = np.where((k >= 0) & np.isfinite(tref), out, np.nan)
    return out.reshape(shape) if shape else np.asarray(out[0])


def thermocline_depth(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    spacing: float | None = 1.0,
    refine: bool = False,
) -> tuple[FloatArray, FloatArray]:
    r"""Thermocline depth as the maximum of the binned gradient (rLakeAnalyzer ``thermo.depth``).

    The cast is averaged in bins ``[k·Δ, (k+1)·Δ)``; G = −dT/dz is taken
    between consecutive non-empty bins; the thermocline depth is the midpoint of
    the bin pair with the largest G — the definition of ``thermo.depth`` in
    rLakeAnalyzer (Read et al. 2011), applied to temperature instead of density.
    With ``refine=True`` the depth is moved between the two bins by the slopes
    of G on either side, as ``thermo.depth`` does.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(..., n_levels)`` [m], [°C].
    spacing : float or None, default 1.0
        Bin width Δ [m]; ``None`` uses the levels as they are.
    refine : bool, default False
        Apply rLakeAnalyzer's interpolation between the two levels.

    Returns
    -------
    depth : numpy.ndarray
        Thermocline depth [m].
    gradient : numpy.ndarray
        The maximum binned G [°C/m].

    References
    ----------
    Read, J. S., Hamilton, D. P., Jones, I. D., Muraoka, K., Winslow, L. A.,
    Kroiss, R., Wu, C. H. and Gaiser, E. (2011). Derivation of lake mixing and
    stratification indices from high-resolution lake buoy data. *Environmental
    Modelling & Software* 26, 1325–1336. https://doi.org/10.1016/j.envsoft.2011.05.006

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 30.0, 0.1)
    >>> zt, g = thermocline_depth(z, 20 - 5 * np.tanh((z - 12.0) / 2))
    >>> float(zt), round(float(g), 2)
    (12.0, 2.4)
    """
    from ctdkit.binning import bin_edges, bin_index, bin_mean

    t = as_float_array(temperature, "temperature")
    shape = t.shape[:-1]
    if t.ndim == 0 or t.shape[-1] < 2:  # no pair of levels: no gradient
        nan = np.full(shape, np.nan)
        return nan, nan.copy()
    if spacing is not None and not refine:  # the one binned-gradient maximum of ctdkit
        from ctdkit.gradient.kernels import bin_gradient_max

        z = np.broadcast_to(as_float_array(depth, "depth"), t.shape)
        zc, gc = bin_gradient_max(z, t, check_positive(spacing, "spacing"), label="center")
        return np.asarray(zc, dtype=float), np.asarray(gc, dtype=float)
    t2 = np.atleast_2d(t).reshape(-1, t.shape[-1])
    z2 = np.broadcast_to(as_float_array(depth, "depth"), t.shape).reshape(t2.shape)
    if spacing is not None:
        spacing = check_positive(spacing, "spacing")
        edges = bin_edges(z2, spacing)
        zb, _ = bin_mean(bin_index(z2, edges), z2, edges.size - 1)
        centers = 0.5 * (edges[:-1] + edges[1:])
        tb, cnt = bin_mean(bin_index(z2, edges), t2, edges.size - 1)
        zb = np.where(cnt > 0, centers, np.nan)
    else:
        zb, tb = z2, t2
    zs, ts, valid = sort_rows(zb, tb)
    if zs.shape[-1] < 2:  # one bin: no gradient
        nan = np.full(shape, np.nan)
        return nan, nan.copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        g = -(ts[:, 1:] - ts[:, :-1]) / (zs[:, 1:] - zs[:, :-1])
    fill = np.where(np.isfinite(g), g, -np.inf)
    k = np.argmax(fill, axis=-1)
    rows = np.arange(t2.shape[0])
    gmax = fill[rows, k]
    zmid = 0.5 * (zs[rows, k] + zs[rows, k + 1])
    if refine:
        km, kp = np.maximum(k - 1, 0), np.minimum(k + 1, g.shape[-1] - 1)
        zmid_all = 0.5 * (zs[:, 1:] + zs[:, :-1])
        with np.errstate(invalid="ignore", divide="ignore"):
            sdn = -(zmid_all[rows, kp] - zmid_all[rows, k]) / (g[rows, kp] - g[rows, k])
            sup = (zmid_all[rows, k] - zmid_all[rows, km]) / (g[rows, k] - g[rows, km])
            up, dn = zs[rows, k], zs[rows, k + 1]
            ref = dn * (sdn / (sdn + sup)) + up * (sup / (sdn + sup))
        use = (k > 0) & (k < g.shape[-1] - 1) & np.isfinite(ref)
        zmid = np.where(use, ref, zmid)
    bad = ~np.isfinite(gmax)
    zmid = np.where(bad, np.nan, zmid)
    gmax = np.where(bad, np.nan, gmax)
    if shape:
        return zmid.reshape(shape), gmax.reshape(shape)
    return np.asarray(zmid[0]), np.asarray(gmax[0])
