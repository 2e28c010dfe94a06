r"""Environment block: the temperature field T(z, t) the simulated vehicle swims in.

A :class:`Field` is a table of temperature on a regular depth grid at one or
more times, evaluated in the kernel by bilinear interpolation, with the truth
(depth and value of the maximum gradient G = −dT/dz) at each time.

Sources (numpy only; the xarray front end is :func:`ctdkit.esc.replay.field_from_dataset`):

* an analytic profile of :mod:`ctdkit.analytic` (static or time-varying),
  tabulated on a 1 cm grid (and every 5 s in time): the linear-interpolation
  error is below 1e-6 °C on the thesis profiles, and the truth comes from the
  profile's exact ``z_max_gradient(t)``/``max_gradient(t)``;
* a callable ``T(z)`` or ``T(z, t)``;
* a recorded cast (depth, temperature samples), bin-averaged onto a regular grid
  (default 0.5 m) with empty bins filled by linear interpolation;
* several binned profiles at given times (a sequence of casts, or the legs of a
  yo-yo log at their mid-times), interpolated linearly in time.

**Outside the recorded range** (above the shallowest or below the deepest bin,
before the first or after the last time) the nearest value is held: the
temperature is constant there, so the measured gradient is zero (a sensor
outside the record sees no gradient) and the ESC is not attracted out of the
data.  The truth of a recorded field is the maximum of the centred-difference
gradient of its table.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_positive
from ctdkit.analytic import AnalyticProfile
from ctdkit.binning import bin_average_array

__all__ = [
    "Field",
    "field_from_analytic",
    "field_from_cast",
    "field_from_function",
    "field_from_profiles",
]

#: Depth step of tabulated analytic/callable fields [m].
ANALYTIC_DZ = 0.01
#: Time step of tabulated time-varying analytic/callable fields [s].
ANALYTIC_DT = 5.0


@dataclass(frozen=True)
class Field:
    """Tabulated temperature field T(z, t).

    Attributes
    ----------
    z0, dz : float
        First depth and step of the regular depth grid [m].
    temperature : numpy.ndarray
        Temperature [°C], shape ``(n_times, n_depths)``.
    times : numpy.ndarray
        Increasing times of the rows [s], shape ``(n_times,)``.
    z_true, g_true : numpy.ndarray
        Depth [m] and value [°C/m] of the maximum gradient −dT/dz at each time.
    name : str
        Description of the source.
    recorded : bool
        True for a field built from measurements (a cast, legs of a log, a
        chain): :func:`ctdkit.esc.replay` then uses the recorded-data defaults
        of :mod:`ctdkit.esc.recorded`.
    """

    z0: float
    dz: float
    temperature: FloatArray
    times: FloatArray
    z_true: FloatArray
    g_true: FloatArray
    name: str = "field"
    recorded: bool = False

    def __post_init__(self) -> None:
        t = self.temperature
        if t.ndim != 2 or t.shape[1] < 2 or not np.isfinite(t).all():
            raise ValueError(
                f"Field.temperature must be finite with shape (n_times, n_depths >= 2); "
                f"found shape {t.shape}"
            )
        if self.times.shape != (t.shape[0],) or np.any(np.diff(self.times) <= 0):
            raise ValueError(
                f"Field.times must be increasing with {t.shape[0]} values; found {self.times}"
            )

    @property
    def depth(self) -> FloatArray:
        """Depth grid [m]."""
        return np.asarray(self.z0 + self.dz * np.arange(self.temperature.shape[1]), np.float64)

    @property
    def time_varying(self) -> bool:
        """True when the field has more than one time."""
        return self.times.size > 1

    def __call__(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:
        """Temperature [°C] at depth ``z`` [m], time ``t`` [s] (the kernel's interpolation).

        Examples
        --------
        >>> from ctdkit.analytic import ParabolaProfile
        >>> f = field_from_analytic(ParabolaProfile(), (0.0, 30.0))
        >>> round(float(f(15.0)), 4), round(float(f(-5.0)), 4)   # held above 0 m
        (27.75, 30.0)
        """
        z = as_float_array(z, "z")
        t = np.broadcast_to(as_float_array(t, "t"), z.shape)
        f = np.clip((z - self.z0) / self.dz, 0.0, self.temperature.shape[1] - 1.0)
        j = np.minimum(f.astype(np.int64), self.temperature.shape[1] - 2)
        w = f - j
        rows = self.temperature
        if self.times.size == 1:
            return rows[0, j] + w * (rows[0, j + 1] - rows[0, j])
        tc = np.clip(t, self.times[0], self.times[-1])
        i = np.clip(np.searchsorted(self.times, tc) - 1, 0, self.times.size - 2)
        u = (tc - self.times[i]) / (self.times[i + 1] - self.times[i])
        # only the two stored profiles around each query time (not every time: memory)
        ta = rows[i, j] + w * (rows[i, j + 1] - rows[i, j])
        tb = rows[i + 1, j] + w * (rows[i + 1, j + 1] - rows[i + 1, j])
        return ta + u * (tb - ta)

    def rescaled(self, time_scale: float) -> Field:
        """The same field replayed ``time_scale`` times faster (times divided by it).

        Examples
        --------
        >>> f = field_from_profiles([0, 86400], [0.0, 1.0], [[20.0, 19.0], [21.0, 19.0]])
        >>> f.rescaled(100).times[[0, -1]].tolist()
        [0.0, 864.0]
        """
        scale = check_positive(time_scale, "time_scale")
        if scale == 1.0 or self.times.size == 1:
            return self
        return replace(self, times=self.times / scale, name=f"{self.name} (×{scale:g} faster)")

    def truth_within(self, z_top: float, z_bottom: float) -> Field:
        """The same field with its truth taken only over depths in ``[z_top, z_bottom]`` [m].

        A recorded cast's largest gradient may sit outside the mission limits
        (a surface artefact above ``z_top``, a deep step below ``z_bottom``);
        the tracker can only be judged against the maximum it can reach.  A
        maximum shared by a run of depths (the linear segment between two
        levels of a sparse cast) is placed at the run's middle, the convention
        of a 1 m-binned maximum, not at whichever end rounding favours (a
        static cast; a T(z, t) keeps the first maximum of each row).

        Examples
        --------
        >>> z = np.arange(0.0, 30.0, 0.5)
        >>> f = field_from_cast(z, 20 - 3 * np.tanh(z - 1) - np.tanh((z - 15) / 2))
        >>> float(f.z_true[0]), float(f.truth_within(3.0, 30.0).z_true[0])
        (1.25, 15.25)
        """
        z = self.depth
        keep = (z >= z_top) & (z <= z_bottom)
        if keep.sum() < 3:
            return self
        g = -np.gradient(self.temperature, z, axis=-1)
        g = np.where(keep[None, :], g, -np.inf)
        k = np.argmax(g, axis=-1)
        gt = np.take_along_axis(g, k[:, None], axis=-1)[:, 0]
        if self.times.size > 1:  # T(z, t): the tracker tables pin this truth (issue #16 item 5)
            return replace(self, z_true=z[k], g_true=gt)
        return replace(self, z_true=np.array([_middle_of_tie(z, g[0])]), g_true=gt)

    def truth(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Depth [m] and value [°C/m] of the maximum gradient at times ``t`` [s]."""
        t = as_float_array(t, "t")
        if self.times.size == 1:
            shape = np.shape(t)
            return np.full(shape, self.z_true[0]), np.full(shape, self.g_true[0])
        return np.interp(t, self.times, self.z_true), np.interp(t, self.times, self.g_true)


def _grid(z_range: tuple[float, float], dz: float) -> FloatArray:
    lo, hi = float(z_range[0]), float(z_range[1])
    if not hi > lo:
        raise ValueError(f"z_range must be (shallow, deep) with deep > shallow; found {z_range}")
    n = int(np.ceil((hi - lo) / dz - 1e-9)) + 1
    return np.asarray(lo + dz * np.arange(n), dtype=np.float64)


def _middle_of_tie(z: FloatArray, g: FloatArray, rtol: float = 1e-9) -> float:
    """Depth [m] of the maximum of ``g``; the middle of a contiguous run of tied maxima."""
    k = int(np.argmax(g))
    tie = g >= g[k] - rtol * abs(g[k])
    a = b = k
    while a > 0 and tie[a - 1]:
        a -= 1
    while b + 1 < g.size and tie[b + 1]:
        b += 1
    return float((z[a] + z[b]) / 2)


def _table_truth(z: FloatArray, temperature: FloatArray) -> tuple[FloatArray, FloatArray]:
    g = -np.gradient(temperature, z, axis=-1)
    k = np.argmax(g, axis=-1)
    return z[k], np.take_along_axis(g, k[:, None], axis=-1)[:, 0]


def field_from_analytic(
    profile: AnalyticProfile,
    z_range: tuple[float, float],
    *,
    duration: float = 0.0,
    dz: float = ANALYTIC_DZ,
    dt: float = ANALYTIC_DT,
) -> Field:
    """Tabulate an analytic profile over ``z_range`` [m] (and ``[0, duration]`` s if it varies).

    Examples
    --------
    >>> from ctdkit.analytic import TimeVaryingParabolaProfile
    >>> f = field_from_analytic(TimeVaryingParabolaProfile(), (0, 30), duration=3000)
    >>> [float(z) for z in f.truth([0.0, 1500.0])[0]]
    [12.0, 15.0]
    """
    z = _grid(z_range, check_positive(dz, "dz"))
    if profile.time_varying:
        times = np.arange(0.0, max(duration, dt) + dt / 2, check_positive(dt, "dt"))
    else:
        times = np.zeros(1)
    table = np.asarray(profile.temperature(z[None, :], times[:, None]), dtype=np.float64)
    table = np.broadcast_to(table, (times.size, z.size)).copy()
    zt = np.broadcast_to(np.asarray(profile.z_max_gradient(times), float), times.shape)
    gt = np.broadcast_to(np.asarray(profile.max_gradient(times), float), times.shape)
    return Field(float(z[0]), dz, table, times, zt.copy(), gt.copy(), profile.name)


def field_from_function(
    func: Callable[..., ArrayLike],
    z_range: tuple[float, float],
    *,
    times: ArrayLike | None = None,
    dz: float = ANALYTIC_DZ,
) -> Field:
    """Tabulate a callable ``T(z)`` (or ``T(z, t)`` when ``times`` [s] are given).

    Examples
    --------
    >>> f = field_from_function(lambda z: 20 - 0.1 * z, (0, 10))
    >>> round(float(f(5.0)), 6)
    19.5
    """
    z = _grid(z_range, check_positive(dz, "dz"))
    if times is None:
        t = np.zeros(1)
        table = np.asarray(func(z), dtype=np.float64)[None, :]
    else:
        t = as_float_array(times, "times", ndim=1, min_size=1)
        table = np.asarray(func(z[None, :], t[:, None]), dtype=np.float64)
    table = np.broadcast_to(table, (t.size, z.size)).copy()
    zt, gt = _table_truth(z, table)
    return Field(float(z[0]), dz, table, t, zt, gt, getattr(func, "__name__", "function"))


def _fill(z: FloatArray, t: FloatArray, what: str) -> FloatArray:
    ok = np.isfinite(t)
    if ok.sum() < 2:
        raise ValueError(f"{what} has fewer than 2 finite binned temperatures; found {ok.sum()}")
    return np.interp(z, z[ok], t[ok])


def field_from_cast(
    depth: ArrayLike, temperature: ArrayLike, *, spacing: float = 0.5, name: str = "cast"
) -> Field:
    """Bin a recorded cast onto a regular grid of ``spacing`` [m] and make a static field.

    Examples
    --------
    >>> z = np.linspace(0, 20, 401)
    >>> f = field_from_cast(z, 20 - 2 * np.tanh((z - 10) / 2))
    >>> float(f.z_true[0])
    10.25
    """
    z = as_float_array(depth, "depth", ndim=1, min_size=2)
    t = as_float_array(temperature, "temperature", ndim=1)
    ok = np.isfinite(z) & np.isfinite(t)
    if ok.sum() < 2:
        raise ValueError(
            f"{name} has fewer than 2 samples with finite depth and temperature; "
            f"found {int(ok.sum())}"
        )
    res = bin_average_array(z[ok], t[ok], check_positive(spacing, "spacing"))
    table = _fill(res.centers, res.mean, name)[None, :]
    zt, gt = _table_truth(res.centers, table)
    return Field(float(res.centers[0]), spacing, table, np.zeros(1), zt, gt, name, True)


def field_from_profiles(
    times: ArrayLike,
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    name: str = "profiles",
    substeps: int = 8,
) -> Field:
    """Time-varying field from binned profiles on a common regular grid.

    Between two profiles the field is their linear blend in time.  The
    maximum of a blend does not move linearly (it stays on one profile's peak,
    then jumps to the other's), so the blend is tabulated at ``substeps``
    instants per interval and the truth taken on each: the field (and what
    the sensors see) is unchanged, only its truth is exact at those instants.

    Parameters
    ----------
    times : array_like
        Time of each profile [s], increasing, shape ``(n,)``.
    depth : array_like
        Regular depth grid [m], shape ``(m,)``.
    temperature : array_like
        Temperature [°C], shape ``(n, m)``; NaNs are filled along depth.
    substeps : int, default 8
        Rows per interval between two profiles (1: only the profiles).

    Examples
    --------
    >>> z = np.arange(0.0, 20.5, 0.5)
    >>> temp = np.stack([20 - np.tanh((z - c) / 2) for c in (8.0, 12.0)])
    >>> f = field_from_profiles([0, 100], z, temp)
    >>> [float(v) for v in f.truth([0, 25, 75, 100])[0]]
    [8.0, 8.0, 12.0, 12.0]
    """
    t = as_float_array(times, "times", ndim=1, min_size=1)
    z = as_float_array(depth, "depth", ndim=1, min_size=2)
    temp = as_float_array(temperature, "temperature", ndim=2)
    if temp.shape != (t.size, z.size):
        raise ValueError(
            f"temperature must have shape (len(times), len(depth)) = {(t.size, z.size)}; "
            f"found {temp.shape}"
        )
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ValueError(f"substeps must be an int >= 1; found {substeps!r}")
    dz = float(z[1] - z[0])
    if not np.allclose(np.diff(z), dz):
        raise ValueError("depth must be a regular grid (constant spacing)")
    order = np.argsort(t)
    table = np.stack([_fill(z, temp[i], f"{name}[{i}]") for i in order])
    t = t[order]
    if substeps > 1 and t.size > 1:
        u = np.arange(substeps) / substeps
        t = np.r_[(t[:-1, None] + u * np.diff(t)[:, None]).ravel(), t[-1]]
        a, b = table[:-1, None, :], table[1:, None, :]
        table = np.concatenate([(a + u[None, :, None] * (b - a)).reshape(-1, z.size), table[-1:]])
    zt, gt = _table_truth(z, table)
    return Field(float(z[0]), dz, table, t, zt, gt, name, True)
