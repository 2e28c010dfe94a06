r"""Multi-sensor least-squares slopes and the moving-vehicle sampling of thesis ch. 5.

A vehicle carries ``n`` temperature sensors at fixed offsets along its body.
At each logging instant the ``n`` readings ``(z_k, T_k)`` give the least-squares
line ``T = a0 + a1·z`` (eq. 5.6–5.7) whose slope ``a1`` is the vertical
temperature derivative dT/dz at the middle of the array.  ctdkit reports it as
the gradient ``G = −a1`` (positive where temperature falls with depth) and as
``dtdz = a1``.

Pure numpy: everything is vectorised over any number of leading dimensions
(positions, realisations, casts), the sensor axis is last.

Sensor offsets are measured **upwards from the deepest sensor** [m]: a sensor
with offset ``o`` on a vehicle whose deepest sensor is at depth ``z`` is at
depth ``z − o``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_positive

__all__ = [
    "slope_weights",
    "TABLE_5_1",
    "SlopeResult",
    "VehicleRecord",
    "array_slopes",
    "fit_sensor_slopes",
    "lsq_slope",
    "profile_function",
    "sensor_offsets",
    "simulate_vehicle",
    "vehicle_track",
]

#: Thesis table 5.1: number of sensors → spacing between them [m] over a 1 m body.
TABLE_5_1: dict[int, float] = {6: 0.2, 5: 0.25, 4: 0.33, 3: 0.5, 2: 1.0}


def sensor_offsets(n_sensors: int, body_length: float = 1.0) -> FloatArray:
    """Evenly spaced sensor offsets over a body length (thesis table 5.1).

    Parameters
    ----------
    n_sensors : int
        Number of sensors (≥ 2).
    body_length : float, default 1.0
        Distance between the deepest and the shallowest sensor [m].

    Returns
    -------
    numpy.ndarray
        ``n_sensors`` offsets from 0 to ``body_length`` [m], upwards from the
        deepest sensor; the spacing is ``body_length / (n_sensors − 1)``.

    Examples
    --------
    >>> sensor_offsets(5)
    array([0.  , 0.25, 0.5 , 0.75, 1.  ])
    """
    if isinstance(n_sensors, bool) or not isinstance(n_sensors, (int, np.integer)):
        raise TypeError(f"n_sensors must be an integer; found {n_sensors!r}")
    if n_sensors < 2:
        raise ValueError(f"n_sensors must be >= 2; found {n_sensors}")
    length = check_positive(body_length, "body_length")
    return np.linspace(0.0, length, int(n_sensors))


@dataclass(frozen=True)
class SlopeResult:
    """Least-squares slope of the readings of a sensor array (eq. 5.6–5.7).

    All arrays have the leading shape of the input (the sensor axis removed).

    Attributes
    ----------
    dtdz : numpy.ndarray
        Slope ``a1`` of ``T = a0 + a1·z``, the derivative dT/dz [°C/m].
    gradient : numpy.ndarray
        ``−dtdz`` [°C/m], positive where temperature falls with depth.
    depth : numpy.ndarray
        Reference depth: the middle of the array, ``(z_min + z_max)/2`` [m].
    temperature : numpy.ndarray
        Value of the fitted line at ``depth`` [°C].
    n_sensors : numpy.ndarray
        Number of valid (finite) readings used at each position.
    """

    dtdz: FloatArray
    gradient: FloatArray
    depth: FloatArray
    temperature: FloatArray
    n_sensors: np.ndarray


def slope_weights(offsets: ArrayLike) -> FloatArray:
    r"""Weights ``w`` with ``a1 = Σ w_k T_k`` for sensors at fixed ``offsets`` (no NaN readings).

    ``w_k = (z_k − z̄) / Σ_j (z_j − z̄)²``, the closed form of eq. 5.7 used by
    :func:`lsq_slope`; a real-time loop with a fixed array (the ESC sensors)
    applies them as a dot product.

    Examples
    --------
    >>> slope_weights([-0.5, 0.0, 0.5])
    array([-1.,  0.,  1.])
    """
    o = as_float_array(offsets, "offsets", ndim=1, min_size=2)
    c = o - o.mean()
    ss = float(np.sum(c**2))
    if ss == 0:
        raise ValueError(f"offsets must not all be equal; found {o.tolist()}")
    return c / ss


def lsq_slope(depth: ArrayLike, values: ArrayLike) -> FloatArray:
    r"""Slope of the least-squares line through ``(depth, values)`` along the last axis.

    Parameters
    ----------
    depth, values : array_like
        Sensor depths [m] and readings, broadcastable, sensor axis last.
        NaN readings are ignored; fewer than two valid readings give NaN.

    Returns
    -------
    numpy.ndarray
        Slope ``a1`` [values per m] with the sensor axis removed.

    Notes
    -----
    The pseudo-inverse solution ``X = (AᵀA)⁻¹AᵀB`` of eq. 5.7 with
    ``A = [1, z_k]`` has the closed form

    .. math:: a_1 = \frac{\sum_k (z_k - \bar z)(T_k - \bar T)}{\sum_k (z_k - \bar z)^2},

    which is what is computed (centred sums, no loop over positions).  The
    weight of a sensor is proportional to ``z_k − z̄``: the middle sensor of three
    evenly spaced ones has weight zero, so three sensors give exactly the slope
    of the two end sensors (thesis fig. 5.5).

    Examples
    --------
    >>> float(lsq_slope([0.0, 0.5, 1.0], [20.0, 19.0, 18.5]))
    -1.5
    """
    z = as_float_array(depth, "depth")
    v = as_float_array(values, "values")
    try:
        z, v = np.broadcast_arrays(z, v)
    except ValueError:
        raise ValueError(
            f"Shapes of depth and values must broadcast; found {z.shape} and {v.shape}"
        ) from None
    return _fit(z, v)[0]


def _fit(z: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray]:
    """Slope, middle depth, line value there and valid count (sensor axis last)."""
    if z.ndim == 0 or z.shape[-1] < 2:
        raise ValueError(f"need at least 2 sensors along the last axis; found shape {z.shape}")
    ok = np.isfinite(z) & np.isfinite(v)
    n = ok.sum(axis=-1)
    zc = np.where(ok, z, 0.0)
    vc = np.where(ok, v, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        zbar = zc.sum(axis=-1) / n
        vbar = vc.sum(axis=-1) / n
        dz = np.where(ok, z - zbar[..., None], 0.0)
        sxx = (dz * dz).sum(axis=-1)
        sxy = (dz * np.where(ok, v - vbar[..., None], 0.0)).sum(axis=-1)
        slope = np.where((n >= 2) & (sxx > 0), sxy / sxx, np.nan)
        zmid = 0.5 * (np.where(ok, z, np.inf).min(axis=-1) + np.where(ok, z, -np.inf).max(axis=-1))
    zmid = np.where(n >= 2, zmid, np.nan)
    tmid = vbar + slope * (zmid - zbar)
    return slope, zmid, tmid, n


def fit_sensor_slopes(values: ArrayLike, depth: ArrayLike) -> SlopeResult:
    """Least-squares slope of recorded multi-channel temperature (eq. 5.6–5.7).

    Parameters
    ----------
    values : array_like, shape (..., n_sensors)
        Temperature of each sensor [°C], sensor axis last (e.g. the
        ``temperature``, ``temperature_2``, … channels stacked).
    depth : array_like, shape (..., n_sensors)
        Depth of each sensor at the same instants [m, positive down],
        broadcastable against ``values`` (a fixed ``(n_sensors,)`` vector of
        depths is fine).

    Returns
    -------
    SlopeResult
        ``dtdz`` = a1, ``gradient`` = −a1, reference ``depth`` (array middle).

    Raises
    ------
    ValueError
        If the shapes do not broadcast or there are fewer than two sensors.

    Notes
    -----
    Thesis §5.1.1, eq. 5.6–5.7 (see :func:`lsq_slope`).  NaN readings are left
    out of the fit at that instant; fewer than two valid readings give NaN.

    Examples
    --------
    >>> r = fit_sensor_slopes([[20.0, 19.0]], [[10.0, 11.0]])
    >>> float(r.gradient[0]), float(r.dtdz[0]), float(r.depth[0])
    (1.0, -1.0, 10.5)
    """
    v = as_float_array(values, "values")
    z = as_float_array(depth, "depth")
    try:
        z, v = np.broadcast_arrays(z, v)
    except ValueError:
        raise ValueError(
            f"Shapes of values and depth must broadcast; found {v.shape} and {z.shape}"
        ) from None
    slope, zmid, tmid, n = _fit(z, v)
    return SlopeResult(dtdz=slope, gradient=-slope, depth=zmid, temperature=tmid, n_sensors=n)


TemperatureFunction = Callable[[FloatArray], FloatArray]


def profile_function(profile: Any) -> TemperatureFunction:
    """A function ``T(z)`` [°C] from a profile given in any of the forms ctdkit accepts.

    Parameters
    ----------
    profile : AnalyticProfile, callable, Dataset or (depth, temperature)
        An :mod:`ctdkit.analytic` profile (its ``temperature``), a callable
        ``T(z)``, a binned cast (an object with a ``depth`` dimension and
        ``temperature`` / ``depth`` variables, e.g. an :class:`xarray.Dataset`),
        or a pair of 1-D arrays.  Tabulated profiles are interpolated linearly;
        outside their depth range the function returns NaN (the range is the
        function's ``depth_range`` attribute).

    Returns
    -------
    callable
        ``T(z)`` accepting any array of depths [m].

    Raises
    ------
    TypeError
        For an unsupported object.

    Examples
    --------
    >>> f = profile_function(([0.0, 10.0], [20.0, 10.0]))
    >>> f(np.array([5.0, 12.0]))
    array([15., nan])
    """
    temp = getattr(profile, "temperature", None)
    if callable(temp):
        return lambda z: np.asarray(temp(z), dtype=np.float64)
    dims = getattr(profile, "dims", None)
    if dims is not None and "depth" in dims:
        if "cast" in dims:
            raise ValueError(
                "profile has a 'cast' dimension; select one cast (ds.isel(cast=i)) first"
            )
        zt = np.asarray(profile["depth"].values, dtype=np.float64)
        tt = np.asarray(profile["temperature"].values, dtype=np.float64)
        return _tabulated(zt, tt)
    if callable(profile):
        return lambda z: np.asarray(profile(z), dtype=np.float64)
    if isinstance(profile, (tuple, list)) and len(profile) == 2:
        return _tabulated(
            as_float_array(profile[0], "depth", ndim=1),
            as_float_array(profile[1], "temperature", ndim=1),
        )
    raise TypeError(
        "profile must be an analytic profile, a callable T(z), a binned Dataset with dim "
        f"'depth' or a (depth, temperature) pair; found {type(profile).__name__}"
    )


def _tabulated(z: FloatArray, t: FloatArray) -> TemperatureFunction:
    if z.shape != t.shape or z.ndim != 1:
        raise ValueError(
            f"Shapes of depth and temperature must match (1-D); found {z.shape} and {t.shape}"
        )
    ok = np.isfinite(z) & np.isfinite(t)
    z, t = z[ok], t[ok]
    if z.size < 2:
        raise ValueError(f"profile needs at least 2 finite (depth, temperature); found {z.size}")
    order = np.argsort(z)
    z, t = z[order], t[order]

    def f(x: FloatArray) -> FloatArray:
        x = np.asarray(x, dtype=np.float64)
        return np.interp(x, z, t, left=np.nan, right=np.nan)

    f.depth_range = (float(z[0]), float(z[-1]))  # type: ignore[attr-defined]
    return f


def array_slopes(profile: Any, depth: ArrayLike, offsets: ArrayLike) -> SlopeResult:
    """Slope seen by a sensor array whose deepest sensor is at ``depth`` in ``profile``.

    Parameters
    ----------
    profile : AnalyticProfile, callable, Dataset or (depth, temperature)
        The water column, see :func:`profile_function`.
    depth : array_like
        Depth of the deepest sensor at each position [m]; any shape.
    offsets : array_like, shape (n_sensors,)
        Sensor offsets upwards from the deepest sensor [m], e.g.
        :func:`sensor_offsets`.

    Returns
    -------
    SlopeResult
        With the shape of ``depth``.

    Examples
    --------
    A linear profile gives its exact slope at every position:

    >>> r = array_slopes(lambda z: 20 - 0.5 * z, [10.0, 20.0], sensor_offsets(4))
    >>> r.gradient.round(12).tolist(), r.depth.tolist()
    ([0.5, 0.5], [9.5, 19.5])
    """
    off = as_float_array(offsets, "offsets", ndim=1, min_size=2)
    z = as_float_array(depth, "depth")[..., None] - off
    return fit_sensor_slopes(profile_function(profile)(z), z)


@dataclass(frozen=True)
class VehicleRecord:
    """Per-sensor records of a simulated vehicle crossing a profile.

    Attributes
    ----------
    time : numpy.ndarray, shape (n_samples,)
        Time since the start [s].
    depth : numpy.ndarray, shape (n_samples, n_sensors)
        Depth of each sensor [m].
    temperature : numpy.ndarray, shape (n_samples, n_sensors)
        Reading of each sensor [°C] (noise-free).
    offsets : numpy.ndarray, shape (n_sensors,)
        Sensor offsets upwards from the deepest sensor [m].
    """

    time: FloatArray
    depth: FloatArray
    temperature: FloatArray
    offsets: FloatArray

    def slopes(self) -> SlopeResult:
        """Least-squares slope at every sample (:func:`fit_sensor_slopes`)."""
        return fit_sensor_slopes(self.temperature, self.depth)


def vehicle_track(
    offsets: ArrayLike,
    *,
    speed: float = 1.0,
    log_period: float = 0.015,
    start_depth: float = 30.0,
    end_depth: float = 0.0,
) -> tuple[FloatArray, FloatArray]:
    """Times [s] and sensor depths [m] of a vehicle moving at constant speed.

    The vehicle logs every ``log_period`` seconds, moving ``speed·log_period``
    metres between samples, from ``start_depth`` towards ``end_depth``.  Moving
    up (``start_depth > end_depth``) the deepest sensor starts at
    ``start_depth``; moving down the shallowest does.  Sampling stops before any
    sensor leaves the depth interval (thesis §5.1.1 code).

    Returns
    -------
    time : numpy.ndarray, shape (n_samples,)
    depth : numpy.ndarray, shape (n_samples, n_sensors)

    Examples
    --------
    >>> t, z = vehicle_track([0.0, 1.0], log_period=0.5, start_depth=3.0)
    >>> t.tolist(), z[:, 0].tolist()
    ([0.0, 0.5, 1.0, 1.5, 2.0], [3.0, 2.5, 2.0, 1.5, 1.0])
    """
    off = as_float_array(offsets, "offsets", ndim=1, min_size=1)
    if np.any(off < 0) or not np.all(np.isfinite(off)):
        raise ValueError(f"offsets must be finite and >= 0 [m]; found {off.tolist()}")
    step = check_positive(speed, "speed") * check_positive(log_period, "log_period")
    length = float(off.max())
    travel = abs(float(start_depth) - float(end_depth)) - length
    if travel < 0:
        raise ValueError(
            f"the sensor array ({length} m) does not fit between start_depth {start_depth} m "
            f"and end_depth {end_depth} m"
        )
    k = np.arange(int(np.floor(travel / step + 1e-9)) + 1)
    if start_depth > end_depth:
        bottom = start_depth - k * step
    else:
        bottom = start_depth + length + k * step
    return np.asarray(k * log_period, np.float64), bottom[:, None] - off


def simulate_vehicle(
    profile: Any,
    n_sensors: int = 2,
    body_length: float = 1.0,
    *,
    offsets: ArrayLike | None = None,
    speed: float = 1.0,
    log_period: float = 0.015,
    start_depth: float = 30.0,
    end_depth: float = 0.0,
) -> VehicleRecord:
    """Simulate the thesis's sampling of a profile by a moving vehicle (§5.1.1).

    Parameters
    ----------
    profile : AnalyticProfile, callable, Dataset or (depth, temperature)
        The water column, see :func:`profile_function`.
    n_sensors : int, default 2
        Number of evenly spaced sensors over ``body_length`` (ignored when
        ``offsets`` is given).
    body_length : float, default 1.0
        Distance between the end sensors [m] (thesis: 1 m).
    offsets : array_like, optional
        Explicit sensor offsets upwards from the deepest sensor [m].
    speed : float, default 1.0
        Vertical speed [m/s] (thesis: 1 m/s).
    log_period : float, default 0.015
        Logging period [s] (thesis: 15 ms).
    start_depth, end_depth : float, default 30, 0
        The vehicle moves from ``start_depth`` to ``end_depth`` [m] (thesis:
        upward from 30 m).

    Returns
    -------
    VehicleRecord
        ``time`` (n_samples,), ``depth`` and ``temperature`` (n_samples, n_sensors).

    Notes
    -----
    With 1 m/s and 15 ms the vehicle moves 1.5 cm between samples (the thesis
    text says 15 cm; its code computes ``deltaZ = v*t`` = 1.5 cm).  Pass
    ``log_period=0.15`` for the 15 cm reading.

    Examples
    --------
    >>> rec = simulate_vehicle(lambda z: 20 - 0.1 * z, 3)
    >>> rec.depth.shape, rec.depth[0].tolist()
    ((1934, 3), [30.0, 29.5, 29.0])
    >>> float(rec.slopes().gradient.mean().round(12))
    0.1
    """
    off = (
        sensor_offsets(n_sensors, body_length)
        if offsets is None
        else as_float_array(offsets, "offsets", ndim=1, min_size=2)
    )
    t, z = vehicle_track(
        off, speed=speed, log_period=log_period, start_depth=start_depth, end_depth=end_depth
    )
    return VehicleRecord(time=t, depth=z, temperature=profile_function(profile)(z), offsets=off)
