"""Vertical temperature gradients (numpy kernel, vertical axis last).

Sign convention of ctdkit: the **gradient** is ``G = −dT/dz`` [°C/m], positive
where temperature falls with depth (the thesis sign, eq. 6.2); every result
also offers the mathematical ``dtdz = −G``.

Three estimators, each building on the first difference:

* :func:`first_difference` — eq. 4.1–4.4, at the mid-points of consecutive samples;
* :func:`moving_average_gradient` — centred moving average of the first
  difference over ``window`` points (eq. 4.5, fig. 4.6);
* :func:`bin_gradient` — average onto a regular grid of spacing Δ with
  :mod:`ctdkit.binning`, then first difference (fig. 4.7, Δ = 1.6 m).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import check_choice, check_positive, depth_and_values
from ctdkit.binning import bin_edges, bin_index, bin_mean

__all__ = [
    "BIN_LABELS",
    "GradientResult",
    "bin_gradient",
    "bin_gradient_max",
    "first_difference",
    "moving_average_gradient",
]


BinLabel = Literal["mean", "center"]
#: Choices of ``label`` in :func:`bin_gradient`: where a bin sits in depth.
BIN_LABELS = ("mean", "center")


def _scalar_or_array(x: np.ndarray) -> float | np.ndarray:
    return float(x) if np.ndim(x) == 0 else x


@dataclass(frozen=True)
class GradientResult:
    """A vertical gradient profile (one or many casts).

    Attributes
    ----------
    depth : numpy.ndarray
        Depth of each gradient value [m], shape ``(..., m)``; NaN-padded at the
        end of casts with fewer valid values.
    gradient : numpy.ndarray
        ``G = −dT/dz`` [°C/m], same shape as ``depth``.
    method : str
        ``'diff'``, ``'moving-average'`` or ``'bin'``.
    window : int or None
        Moving-average window [points] (``'moving-average'`` only).
    spacing : float or None
        Bin spacing Δ [m] (``'bin'`` only).
    """

    depth: FloatArray
    gradient: FloatArray
    method: str = "diff"
    window: int | None = None
    spacing: float | None = None

    @property
    def dtdz(self) -> FloatArray:
        """The mathematical derivative dT/dz = −G [°C/m]."""
        return -self.gradient

    def _argmax(self) -> tuple[np.ndarray, np.ndarray]:
        g = np.where(np.isfinite(self.gradient), self.gradient, -np.inf)
        if g.shape[-1] == 0:
            nan = np.full(g.shape[:-1], np.nan)
            return nan, nan
        k = np.argmax(g, axis=-1)[..., None]
        valid = np.isfinite(np.take_along_axis(g, k, -1))[..., 0]
        val = np.where(valid, np.take_along_axis(self.gradient, k, -1)[..., 0], np.nan)
        dep = np.where(valid, np.take_along_axis(self.depth, k, -1)[..., 0], np.nan)
        return dep, val

    @property
    def max_gradient(self) -> float | np.ndarray:
        """Largest G [°C/m] of each cast (NaN when a cast has no finite value)."""
        return _scalar_or_array(self._argmax()[1])

    @property
    def z_max_gradient(self) -> float | np.ndarray:
        """Depth of :attr:`max_gradient` [m]."""
        return _scalar_or_array(self._argmax()[0])


def _compress(z: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move the samples with finite z and T to the front of each cast (order kept), NaN after."""
    ok = np.isfinite(z) & np.isfinite(t)
    if ok.all():
        return z, t
    order = np.argsort(~ok, axis=-1, kind="stable")
    keep = np.take_along_axis(ok, order, -1)
    zc = np.where(keep, np.take_along_axis(z, order, -1), np.nan)
    tc = np.where(keep, np.take_along_axis(t, order, -1), np.nan)
    return zc, tc


def first_difference(depth: ArrayLike, temperature: ArrayLike) -> GradientResult:
    """Gradient by first differences of consecutive valid samples, at their mid-points.

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down], broadcastable to ``temperature``.
    temperature : array_like
        Temperature [°C], shape ``(..., n)`` (sample order: down, up or binned).

    Returns
    -------
    GradientResult
        ``n − 1`` values per cast; samples where depth or temperature is NaN
        are skipped (the difference spans them) and the cast is NaN-padded at
        its end; a zero depth step gives NaN.

    Notes
    -----
    Eq. 4.1–4.4: ``dT/dZ_i = (T[i+1] − T[i]) / (Z[i+1] − Z[i])`` at
    ``(Z[i] + Z[i+1]) / 2``; the result holds ``G = −dT/dZ``.

    Examples
    --------
    >>> r = first_difference([0.0, 1.0, 3.0], [20.0, 19.0, 15.0])
    >>> r.depth, r.gradient, r.dtdz
    (array([0.5, 2. ]), array([1., 2.]), array([-1., -2.]))
    """
    z, t = _compress(*depth_and_values(depth, temperature, min_size=1))
    dz = np.diff(z, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.where(dz != 0, np.diff(t, axis=-1) / -dz, np.nan) + 0.0  # + 0.0: no -0.0
    return GradientResult(depth=0.5 * (z[..., 1:] + z[..., :-1]), gradient=g)


def _moving_mean(x: np.ndarray, window: int, min_count: int) -> np.ndarray:
    """NaN-aware mean over ``window`` consecutive values ('valid' positions only)."""
    ok = np.isfinite(x)
    zero = np.zeros((*x.shape[:-1], 1))
    s = np.concatenate([zero, np.cumsum(np.where(ok, x, 0.0), axis=-1)], axis=-1)
    c = np.concatenate([zero, np.cumsum(ok, axis=-1)], axis=-1)
    total = s[..., window:] - s[..., :-window]
    count = c[..., window:] - c[..., :-window]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count >= min_count, total / count, np.nan)


def moving_average_gradient(
    depth: ArrayLike, temperature: ArrayLike, window: int = 10
) -> GradientResult:
    """Centred moving average of the first difference over ``window`` points.

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down], broadcastable to ``temperature``.
    temperature : array_like
        Temperature [°C], shape ``(..., n)``.
    window : int, default 10
        Number of first differences averaged (the thesis compares 10…60).

    Returns
    -------
    GradientResult
        ``n − window`` values per cast, each at the mean depth of the
        differences it averages (so an even window is centred too).  A window
        with fewer than half its values finite gives NaN.

    Raises
    ------
    ValueError
        If ``window`` is not a positive integer or exceeds the number of differences.

    Notes
    -----
    Eq. 4.5: the gradient at ``z(i)`` is the mean of the first differences
    from ``n/2`` points above to ``n/2`` points below.  Large windows (40–60 on
    MARES data) smooth the peak and move the thermocline base (fig. 4.6).

    Examples
    --------
    >>> r = moving_average_gradient([0.0, 1.0, 2.0, 3.0], [20.0, 19.0, 17.0, 16.0], window=2)
    >>> r.depth, r.gradient
    (array([1., 2.]), array([1.5, 1.5]))
    """
    if isinstance(window, bool) or int(window) != window or window < 1:
        raise ValueError(f"window must be a positive integer [points]; found {window!r}")
    window = int(window)
    fd = first_difference(depth, temperature)
    m = fd.gradient.shape[-1]
    if window > m:
        raise ValueError(
            f"window must be at most the number of first differences {m}; found window={window}"
        )
    min_count = (window + 1) // 2
    g = _moving_mean(fd.gradient, window, min_count)
    z = _moving_mean(np.where(np.isfinite(fd.gradient), fd.depth, np.nan), window, min_count)
    return GradientResult(depth=z, gradient=g, method="moving-average", window=window)


def bin_gradient(
    depth: ArrayLike,
    temperature: ArrayLike,
    spacing: float = 1.0,
    *,
    start: float | None = None,
    stop: float | None = None,
    label: BinLabel = "mean",
) -> GradientResult:
    """Fixed-spacing gradient: average into depth bins of width Δ, then first difference.

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down], broadcastable to ``temperature``.
    temperature : array_like
        Temperature [°C], shape ``(..., n)``; any sample order (down, up, loops).
    spacing : float, default 1.0
        Bin width Δ [m] (fig. 4.7 uses 1.6 m).
    start, stop : float, optional
        First and last bin edge [m]; see :func:`ctdkit.binning.bin_edges`.
    label : {'mean', 'center'}, default 'mean'
        Depth of a bin: the mean depth of its valid samples, or its centre
        (rLakeAnalyzer's ``thermo.depth``; :func:`ctdkit.thermocline_depth`).

    Returns
    -------
    GradientResult
        One value between each pair of consecutive non-empty bins, at the
        mid-point of their depths (empty bins are spanned).

    Notes
    -----
    Each bin holds the mean temperature of its valid samples
    (:func:`ctdkit.binning.bin_mean`).  With ``label='mean'`` it also holds their
    mean depth: differencing the means against the mean depths makes the
    estimate exact for a linear profile whatever the sampling inside the bins.
    With ``label='center'`` the bins sit at their centres ``(k + ½)·Δ`` (exact
    for evenly filled bins).  All casts share one grid.

    Examples
    --------
    >>> z = [0.2, 0.8, 1.2, 1.8, 2.5]
    >>> r = bin_gradient(z, [20 - 0.5 * x for x in z], spacing=1.0)
    >>> r.gradient
    array([0.5, 0.5])
    >>> bin_gradient(z, [20 - 0.5 * x for x in z], spacing=1.0, label="center").depth
    array([1., 2.])
    """
    spacing = check_positive(spacing, "spacing")
    check_choice(label, "label", BIN_LABELS)
    z, t = depth_and_values(depth, temperature, min_size=1)
    edges = bin_edges(z, spacing, start=start, stop=stop)
    idx = bin_index(z, edges)
    idx[~np.isfinite(t)] = -1  # a sample counts for the depth mean only where it has a temperature
    t_bin, count = bin_mean(idx, t, edges.size - 1)
    if label == "mean":
        z_bin, _ = bin_mean(idx, z, edges.size - 1)
    else:
        z_bin = np.where(count > 0, 0.5 * (edges[:-1] + edges[1:]), np.nan)
    return replace(first_difference(z_bin, t_bin), method="bin", spacing=spacing)


def bin_gradient_max(
    depth: ArrayLike,
    temperature: ArrayLike,
    spacing: float = 1.0,
    *,
    label: BinLabel = "mean",
) -> tuple[float | np.ndarray, float | np.ndarray]:
    """Depth and value of the largest binned gradient G = −dT/dz of each cast.

    The one definition of "depth of the maximum binned gradient" in ctdkit:
    :func:`bin_gradient` (with ``label``) followed by its maximum.

    Parameters
    ----------
    depth, temperature : array_like
        Depth [m, positive down] and temperature [°C], shape ``(..., n)``.
    spacing : float, default 1.0
        Bin width Δ [m].
    label : {'mean', 'center'}, default 'mean'
        Depth of a bin (see :func:`bin_gradient`): ``'mean'`` is what
        :func:`ctdkit.vertical_gradient` reports as ``z_max_gradient``;
        ``'center'`` is rLakeAnalyzer's ``thermo.depth`` (the midpoint of the two
        bin centres), as :func:`ctdkit.thermocline_depth` reports.

    Returns
    -------
    depth : float or numpy.ndarray
        Depth of the maximum [m], shape ``(...)``; NaN for a cast without a
        finite gradient.
    gradient : float or numpy.ndarray
        The maximum G [°C/m].

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 30.0, 0.1)
    >>> t = 20 - 5 * np.tanh((z - 12.0) / 2)
    >>> zc, g = bin_gradient_max(z, t, label="center")
    >>> round(zc, 6), round(g, 2)
    (12.0, 2.4)
    >>> round(bin_gradient_max(z, t)[0], 2)
    11.95
    """
    r = bin_gradient(depth, temperature, spacing, label=label)
    return r.z_max_gradient, r.max_gradient
