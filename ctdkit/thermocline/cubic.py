"""The cubic of thesis fig. 2.6: T(z) by linear least squares between thermocline top and bottom."""

from __future__ import annotations

import warnings

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array
from ctdkit.thermocline.guess import Guess

__all__ = ["cubic_fit", "cubic_max_gradient", "vertex_stderr"]


def cubic_max_gradient(
    depth: ArrayLike,
    temperature: ArrayLike,
    z_top: ArrayLike,
    z_bottom: ArrayLike,
    *,
    weights: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    r"""Fit the cubic of thesis fig. 2.6 to (T, z) between ``z_top`` and ``z_bottom``.

    T(z) = T₀ + (a z³/3 + b z²/2 + c z)/1000 is fitted by weighted linear least
    squares to the levels with ``z_top <= z <= z_bottom`` (batched over casts; the
    powers are of a centred, scaled depth so the normal equations stay well
    conditioned).  Its derivative G = −(a z² + b z + c)/1000 peaks at
    z = −b/(2a) with value (b²/(4a) − c)/1000 (§4.2.2).

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(n_casts, n_levels)`` or ``(n_levels,)`` [m], [°C].
    z_top, z_bottom : array_like
        Window per cast [m].
    weights : array_like, optional
        Per-level weights (default 1).

    Returns
    -------
    coef : numpy.ndarray
        ``(n_casts, 4)``: ``a, b, c, T₀`` of eq. 6.2.
    cov : numpy.ndarray
        ``(n_casts, 4, 4)`` covariance of ``coef`` (residual variance × (XᵀWX)⁻¹).
    rmse : numpy.ndarray
        RMS residual in the window [°C].
    n : numpy.ndarray
        Levels used.  ``coef``, ``cov`` and ``rmse`` are NaN for a cast with no
        more than four levels in the window (exactly determined) or whose depths do
        not determine a cubic (e.g. repeated depths).

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import ParabolaProfile
    >>> z = np.arange(0.0, 30.5, 0.5)
    >>> coef, cov, rmse, n = cubic_max_gradient(z, ParabolaProfile().temperature(z), 5, 25)
    >>> np.round(coef[0], 6).tolist()
    [1.0, -30.0, 0.0, 30.0]
    """
    t = np.atleast_2d(as_float_array(temperature, "temperature"))
    z = np.broadcast_to(np.atleast_2d(as_float_array(depth, "depth")), t.shape)
    wt = (
        np.ones_like(t)
        if weights is None
        else np.broadcast_to(as_float_array(weights, "weights"), t.shape)
    )
    zt = np.broadcast_to(as_float_array(z_top, "z_top"), t.shape[:1])[:, None]
    zb = np.broadcast_to(as_float_array(z_bottom, "z_bottom"), t.shape[:1])[:, None]
    with np.errstate(invalid="ignore"):
        inside = np.isfinite(z) & np.isfinite(t) & (z >= zt) & (z <= zb) & (wt > 0)
    w = np.where(inside, wt, 0.0)
    zc = 0.5 * (zt + zb)
    hs = np.maximum(0.5 * (zb - zt), 1e-6)
    x = np.where(inside, (z - zc) / hs, 0.0)
    tv = np.where(inside, t, 0.0)
    xp = np.stack([np.ones_like(x), x, x**2, x**3], axis=-1)  # (n, m, 4)
    xw = xp * w[..., None]
    ata = np.einsum("nmi,nmj->nij", xw, xp)
    atb = np.einsum("nmi,nm->ni", xw, tv)
    nn = inside.sum(-1)
    # more levels than the four coefficients (four levels: exactly determined, not a fit),
    # and depths that determine a cubic (not e.g. repeated depths): a degenerate cast is
    # NaN, it never stops the batch
    ok = nn > 4
    ata = np.where(ok[:, None, None], ata, np.eye(4))
    with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ok &= np.linalg.cond(ata) < 1e12
    ata = np.where(ok[:, None, None], ata, np.eye(4))
    pcoef = np.linalg.solve(ata, atb[..., None])[..., 0]
    res = np.where(inside, (xp * pcoef[:, None, :]).sum(-1) - tv, 0.0)
    sw = np.maximum(w.sum(-1), 1e-300)
    rmse = np.sqrt((w * res**2).sum(-1) / sw)
    s2 = (w * res**2).sum(-1) / np.maximum(nn - 4, 1) * nn / sw
    covp = np.linalg.inv(ata) * s2[:, None, None]
    # map p (powers of x) to (a, b, c, T0): a linear map M
    h, c0 = hs[:, 0], zc[:, 0]
    m = np.zeros((t.shape[0], 4, 4))
    m[:, 0, 3] = 3000.0 / h**3
    m[:, 1, 2] = 2000.0 / h**2
    m[:, 1, 3] = -6000.0 * c0 / h**3
    m[:, 2, 1] = 1000.0 / h
    m[:, 2, 2] = -2000.0 * c0 / h**2
    m[:, 2, 3] = 3000.0 * c0**2 / h**3
    u = -c0 / h
    m[:, 3] = np.stack([np.ones_like(u), u, u**2, u**3], axis=-1)
    coef = np.einsum("nij,nj->ni", m, pcoef)
    cov = np.einsum("nij,njk,nlk->nil", m, covp, m)
    bad = ~ok
    coef[bad] = np.nan
    cov[bad] = np.nan
    rmse = np.where(ok, rmse, np.nan)
    return coef, cov, rmse, nn


def vertex_stderr(coef: FloatArray, cov: FloatArray) -> tuple[FloatArray, ...]:
    """Vertex depth [m] and value [°C/m] of G = −(a z² + b z + c)/1000, with their errors."""
    a, b, c = coef[:, 0], coef[:, 1], coef[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        zm = -b / (2 * a)
        gm = (b**2 / (4 * a) - c) / 1000.0
        dz = np.stack([b / (2 * a**2), -1 / (2 * a), 0 * a, 0 * a], axis=-1)
        dg = np.stack([-(b**2) / (4 * a**2), b / (2 * a), -np.ones_like(a), 0 * a], -1) / 1000
        se_z = np.sqrt(np.einsum("ni,nij,nj->n", dz, cov, dz))
        se_g = np.sqrt(np.einsum("ni,nij,nj->n", dg, cov, dg))
    return zm, gm, se_z, se_g


def cubic_fit(z, t, w, g: Guess, zlo, zhi, z_top, z_bottom):
    """The three-parameter fit: the cubic between the given or guessed top and bottom."""
    zt = g.z_top if z_top is None else np.broadcast_to(np.asarray(z_top, float), g.z_top.shape)
    zb = g.z_bottom if z_bottom is None else np.broadcast_to(np.asarray(z_bottom, float), zt.shape)
    zt = np.maximum(zt, zlo)
    zb = np.minimum(zb, zhi)
    coef, cov, rmse, nn = cubic_max_gradient(z, t, zt, zb, weights=w)
    zm, gm, se_z, se_g = vertex_stderr(coef, cov)
    se = np.sqrt(np.maximum(np.einsum("nii->ni", cov), 0.0))
    val = np.stack([coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3], zt, zb, zm, gm], axis=-1)
    nan = np.full_like(zm, np.nan)
    err = np.stack([se[:, 0], se[:, 1], se[:, 2], se[:, 3], nan, nan, se_z, se_g], axis=-1)
    return val, err, rmse, nn
