r"""How many temperature sensors, and how far apart (thesis chapter 5).

Two Monte Carlo studies of the gradient a vehicle measures with a sensor array,
both vectorised over realisations (and spacings) with no Python loop per sample:

* :func:`sensor_count_error` (§5.1.1, eq. 5.8–5.10, fig. 5.3–5.5): ``n`` evenly
  spaced sensors over a body length, least-squares slope (eq. 5.6–5.7) at every
  logged sample of an upward crossing, compared with the first difference of
  the profile at the array's middle.
* :func:`spacing_error` (§5.1.2, eq. 5.11, fig. 5.7–5.8): two sensors ``d``
  apart; error between the maximum of the ideal gradient and the maximum of the
  noisy two-sensor gradient, averaged over realisations, for each ``d``.

Noise (thesis eq. 5.4) lives **on the profile**: each realisation is the ideal
profile plus a noise field drawn on a regular depth grid of step ``dz``; a
sensor at depth ``z`` reads the exact ``T(z)`` plus the noise of the nearest
grid node.  Sensors at the same depth therefore read the same noisy profile, as
in the thesis, which is what makes three evenly spaced sensors give *exactly*
the slope of the two end sensors (fig. 5.5).  Noise models:

* :class:`GradientNoise` — the thesis's one-sided ``0.2·U(0,1)·dT/dz`` (default);
* :class:`GaussianNoise` — white noise of standard deviation σ [°C];
* :class:`OffsetNoise` — a constant calibration offset between the sensors.

Several models can be combined by passing a sequence.  Pure numpy (pandas and
xarray are imported only inside the result's ``to_dataframe``/``to_dataset``).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray, SeedLike
from ctdkit._validation import as_float_array, check_choice, check_positive, make_rng
from ctdkit.sensors.slopes import lsq_slope, profile_function, sensor_offsets, vehicle_track

__all__ = [
    "SPACINGS_PROFILE_1",
    "SPACINGS_PROFILE_2",
    "GaussianNoise",
    "GradientNoise",
    "NoiseModel",
    "OffsetNoise",
    "SensorCountResult",
    "SpacingResult",
    "sensor_count_error",
    "spacing_error",
    "thesis_spacings",
]

#: Spacings [m] of the thesis §5.1.2 for profile 1 (logistic, span ≈ 6 m).
SPACINGS_PROFILE_1 = (
    0.25, 0.3, 0.35, 0.4, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0,
    2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0, 6.5, 7.0,
)  # fmt: skip
#: Spacings [m] of the thesis §5.1.2 for profile 2 (tanh, span ≈ 3.5 m).
SPACINGS_PROFILE_2 = SPACINGS_PROFILE_1[:16]

Reference = Literal["ideal", "noisy"]
_REFERENCES = ("ideal", "noisy")
#: Realisations per vectorised chunk (also the progress-bar unit) and the
#: largest number of values a chunk may hold (bounds memory on long casts).
_CHUNK = 25
_CHUNK_VALUES = 4_000_000


# --------------------------------------------------------------------------- noise models
class NoiseModel:
    """Interface of the noise models.

    ``field`` returns the noise added to the profile on its grid (one row per
    realisation); ``bias`` the constant added to each sensor's readings.
    """

    def field(self, rng: np.random.Generator, dtdz: FloatArray, n_realisations: int) -> FloatArray:
        """Noise field [°C], shape ``(n_realisations, n_grid)``, given dT/dz on the grid."""
        return np.zeros((n_realisations, dtdz.size))

    def bias(self, n_sensors: int) -> FloatArray:
        """Constant offset of each sensor [°C], deepest first, shape ``(n_sensors,)``."""
        return np.zeros(n_sensors)


@dataclass(frozen=True)
class GradientNoise(NoiseModel):
    r"""The thesis's noise, proportional to the local derivative (eq. 5.4).

    .. math:: T_\text{noisy}(z) = T(z) + s \cdot U(0, 1) \cdot \frac{dT}{dz}(z)

    one-sided (``U(0,1)`` uniform on [0, 1)) with ``s = 0.2`` m; dT/dz is the
    signed derivative (negative in a thermocline, so the noise cools).  The
    thesis also writes dT/dZ for the positive gradient (eq. 6.2); ``scale=-0.2``
    gives that reading (the noise warms); the study's results barely change.

    Parameters
    ----------
    scale : float, default 0.2
        ``s`` [m]; a negative value flips the sign of the noise.

    Examples
    --------
    >>> import numpy as np
    >>> f = GradientNoise().field(np.random.default_rng(0), np.array([-1.0, 0.0]), 3)
    >>> f.shape, bool((f[:, 0] <= 0).all() and (f[:, 1] == 0).all())
    ((3, 2), True)
    """

    scale: float = 0.2

    def __post_init__(self) -> None:
        if not np.isfinite(self.scale):
            raise ValueError(f"scale must be finite [m]; found {self.scale!r}")

    def field(self, rng, dtdz, n_realisations):  # noqa: D102
        return self.scale * rng.random((n_realisations, dtdz.size)) * dtdz


@dataclass(frozen=True)
class GaussianNoise(NoiseModel):
    """Gaussian white noise of standard deviation ``sigma`` [°C].

    A Sea-Bird-class thermometer has σ ≈ 0.001–0.002 °C.

    Examples
    --------
    >>> import numpy as np
    >>> f = GaussianNoise(0.002).field(np.random.default_rng(0), np.zeros(10000), 1)
    >>> round(float(f.std()), 3)
    0.002
    """

    sigma: float = 0.002

    def __post_init__(self) -> None:
        check_positive(self.sigma, "sigma", allow_zero=True)

    def field(self, rng, dtdz, n_realisations):  # noqa: D102
        return rng.normal(0.0, self.sigma, (n_realisations, dtdz.size))


@dataclass(frozen=True)
class OffsetNoise(NoiseModel):
    """A constant calibration offset between sensors [°C].

    The shallowest sensor reads ``offset`` more than the deepest, with the ones
    between spread linearly (``−offset/2 … +offset/2``): a slope bias of
    ``offset / body_length`` that no number of sensors removes.

    Examples
    --------
    >>> OffsetNoise(0.01).bias(3).tolist()
    [-0.005, 0.0, 0.005]
    """

    offset: float = 0.001

    def __post_init__(self) -> None:
        if not np.isfinite(self.offset):
            raise ValueError(f"offset must be finite [°C]; found {self.offset!r}")

    def bias(self, n_sensors):  # noqa: D102
        return self.offset * (np.linspace(0.0, 1.0, n_sensors) - 0.5)


Noise = NoiseModel | Sequence[NoiseModel] | None


def _noise_models(noise: Noise) -> tuple[NoiseModel, ...]:
    if noise is None:
        return (GradientNoise(),)
    models = (noise,) if isinstance(noise, NoiseModel) else tuple(noise)
    for m in models:
        if not isinstance(m, NoiseModel):
            raise TypeError(
                "noise must be a NoiseModel (GradientNoise, GaussianNoise, OffsetNoise) or a "
                f"sequence of them; found {type(m).__name__}"
            )
    return models


# --------------------------------------------------------------------------- shared machinery
@dataclass(frozen=True)
class _Grid:
    """The ideal profile on a regular grid and the realisation machinery."""

    z: FloatArray
    temperature: FloatArray
    dtdz: FloatArray
    tfun: Any
    models: tuple[NoiseModel, ...]
    name: str = field(default="profile")
    span: float | None = None

    def node(self, z: FloatArray) -> np.ndarray:
        """Index of the grid node nearest each depth."""
        dz = self.z[1] - self.z[0]
        return np.clip(np.rint((z - self.z[0]) / dz).astype(np.intp), 0, self.z.size - 1)

    def noise(self, rng: np.random.Generator, n: int) -> FloatArray:
        out = np.zeros((n, self.z.size))
        for m in self.models:
            out += m.field(rng, self.dtdz, n)
        return out

    def bias(self, n_sensors: int) -> FloatArray:
        return sum((m.bias(n_sensors) for m in self.models), np.zeros(n_sensors))


def _grid(profile: Any, noise: Noise, dz: float, start_depth: float, end_depth: float) -> _Grid:
    dz = check_positive(dz, "dz")
    lo, hi = sorted((float(start_depth), float(end_depth)))
    tfun = profile_function(profile)
    rng_ = getattr(tfun, "depth_range", None)
    if rng_ is not None and (lo < rng_[0] - 1e-9 or hi > rng_[1] + 1e-9):
        raise ValueError(
            f"the profile covers {rng_[0]:g}…{rng_[1]:g} m but the simulation needs "
            f"{lo:g}…{hi:g} m: pass start_depth/end_depth inside the profile"
        )
    z = np.asarray(lo + dz * np.arange(int(np.floor((hi - lo) / dz + 1e-9)) + 1), np.float64)
    t = tfun(z)
    if z.size < 3 or not np.all(np.isfinite(t)):
        raise ValueError(
            f"the profile must give finite temperatures on {lo:g}…{hi:g} m "
            f"(grid of {z.size} nodes, step dz={dz:g} m)"
        )
    grad = getattr(profile, "gradient", None)
    dtdz = -np.asarray(grad(z), dtype=np.float64) if callable(grad) else np.gradient(t, z)
    span = getattr(profile, "span", None)
    if span is None and hasattr(profile, "attrs"):
        span = profile.attrs.get("true_span")
    name = getattr(profile, "name", None)
    if not isinstance(name, str) and hasattr(profile, "attrs"):
        name = profile.attrs.get("profile_name", "profile")
    return _Grid(
        z=z,
        temperature=t,
        dtdz=dtdz,
        tfun=tfun,
        models=_noise_models(noise),
        name=name if isinstance(name, str) else "profile",
        span=None if span is None else float(span),
    )


def _check_realisations(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n_realisations must be an integer >= 1; found {n!r}")
    return int(n)


def _chunks(total: int, desc: str, per_realisation: int = 1) -> Iterator[int]:
    """Yield chunk sizes summing to ``total``; a tqdm bar if it runs > 2 s on a terminal."""
    chunk = max(1, min(_CHUNK, _CHUNK_VALUES // max(per_realisation, 1)))
    sizes = [min(chunk, total - i) for i in range(0, total, chunk)]
    bar = None
    start = time.perf_counter()
    try:
        for i, size in enumerate(sizes):
            yield size
            done = i + 1
            if bar is None and done < len(sizes) and sys.stderr.isatty():
                elapsed = time.perf_counter() - start
                if elapsed * len(sizes) / done > 2.0:
                    from tqdm.auto import tqdm

                    bar = tqdm(total=total, desc=desc, unit="realisation", initial=0)
                    bar.update(sum(sizes[:done]))
            elif bar is not None:
                bar.update(size)
    finally:
        if bar is not None:
            bar.close()


def _dataframe(index: dict[str, Any], columns: dict[str, Any], attrs: dict[str, Any]):
    import pandas as pd

    ((name, values),) = index.items()
    df = pd.DataFrame(columns, index=pd.Index(values, name=name))
    df.attrs.update(attrs)
    return df


# --------------------------------------------------------------------------- sensor count
@dataclass(frozen=True)
class SensorCountResult:
    """Result of :func:`sensor_count_error` (thesis fig. 5.3–5.4).

    Attributes
    ----------
    n_sensors : numpy.ndarray of int
        Sensor counts.
    spacing : numpy.ndarray
        Spacing between neighbouring sensors [m] (table 5.1).
    e_mean : numpy.ndarray
        Mean absolute error of the least-squares slope (eq. 5.9) [°C/m].
    e_ratio : numpy.ndarray
        ``e_mean / e_mean`` of the first count (two sensors, eq. 5.10).
    depth : numpy.ndarray
        Reference depth (array middle) of every sample [m].
    error_profile : numpy.ndarray, shape (n_counts, n_samples)
        Error ``e(n)`` (eq. 5.8) at each depth, averaged over realisations [°C/m].
    n_realisations : int
        Number of noisy realisations averaged.
    profile : str
        Name of the profile.
    """

    n_sensors: np.ndarray
    spacing: FloatArray
    e_mean: FloatArray
    e_ratio: FloatArray
    depth: FloatArray
    error_profile: FloatArray
    n_realisations: int
    profile: str = "profile"

    def to_dataframe(self):
        """Table of ``spacing_m``, ``e_mean``, ``e_ratio`` indexed by ``n`` (pandas)."""
        return _dataframe(
            {"n": self.n_sensors},
            {"spacing_m": self.spacing, "e_mean": self.e_mean, "e_ratio": self.e_ratio},
            {"profile": self.profile, "n_realisations": self.n_realisations},
        )

    def to_dataset(self):
        """The result as an :class:`xarray.Dataset` with dims ``n_sensors`` and ``depth``."""
        import xarray as xr

        unit = "degree_Celsius m-1"
        return xr.Dataset(
            {
                "spacing": ("n_sensors", self.spacing, {"units": "m"}),
                "e_mean": ("n_sensors", self.e_mean, {"units": unit, "long_name": "eq. 5.9"}),
                "e_ratio": ("n_sensors", self.e_ratio, {"units": "1", "long_name": "eq. 5.10"}),
                "error_profile": (
                    ("n_sensors", "depth"),
                    self.error_profile,
                    {"units": unit, "long_name": "eq. 5.8, mean over realisations"},
                ),
            },
            coords={"n_sensors": self.n_sensors, "depth": ("depth", self.depth, {"units": "m"})},
            attrs={"profile": self.profile, "n_realisations": self.n_realisations},
        )


def sensor_count_error(
    profile: Any,
    n_sensors: Sequence[int] = (2, 3, 4, 5, 6),
    body_length: float = 1.0,
    speed: float = 1.0,
    log_period: float = 0.015,
    *,
    noise: Noise = None,
    n_realisations: int = 100,
    reference: Reference = "ideal",
    start_depth: float = 30.0,
    end_depth: float = 0.0,
    dz: float = 0.005,
    rng: SeedLike = None,
) -> SensorCountResult:
    r"""Error of the n-sensor least-squares gradient versus sensor count (thesis §5.1.1).

    Parameters
    ----------
    profile : AnalyticProfile, callable, Dataset or (depth, temperature)
        The water column (see :func:`ctdkit.sensors.slopes.profile_function`).
    n_sensors : sequence of int, default (2, 3, 4, 5, 6)
        Sensor counts, evenly spaced over ``body_length`` (table 5.1).  The first
        is the denominator of ``e_ratio``.
    body_length : float, default 1.0
        Distance between the end sensors [m].
    speed, log_period : float, default 1.0, 0.015
        Vertical speed [m/s] and logging period [s]; the vehicle moves
        ``speed·log_period`` between samples.
    noise : NoiseModel or sequence, optional
        Default :class:`GradientNoise` (eq. 5.4).
    n_realisations : int, default 100
        Noisy realisations of the profile.
    reference : {'ideal', 'noisy'}, default 'ideal'
        Profile whose first difference (over one grid step ``dz``, at the
        array's middle) is the reference of eq. 5.8.
    start_depth, end_depth : float, default 30, 0
        The crossing, upward from 30 m (thesis).
    dz : float, default 0.005
        Grid step of the profile and of its noise field [m].
    rng : int, Generator or None
        Seed.

    Returns
    -------
    SensorCountResult

    Notes
    -----
    For each count ``n`` and sample ``i``, ``a_n(i)`` is the least-squares slope
    of the ``n`` noisy readings (eq. 5.6–5.7) and

    .. math::

        e(n) = |a_n(i) - \mathrm{diff}(Z(i))|,\quad
        e_\text{mean}(n) = \frac1N\sum_i e(n),\quad
        e_\text{ratio}(n) = e_\text{mean}(n)/e_\text{mean}(2)

    (eq. 5.8–5.10), averaged also over realisations.  The thesis's code
    differences the ideal profile (``diff(T_ideal)``), the default here; with
    ``reference='noisy'`` the reference's own noise (≈ ``0.2·|dT/dz|/dz``) swamps
    the comparison and every count gets the same error.  The same noisy
    realisations are used for every count, so ``e_mean(3) == e_mean(2)`` to
    floating-point precision (fig. 5.5).

    Examples
    --------
    >>> from ctdkit.analytic import ParabolaProfile
    >>> r = sensor_count_error(ParabolaProfile(), n_realisations=4, rng=0)
    >>> bool(np.isclose(r.e_ratio[1], 1.0, rtol=1e-12)), bool(r.e_ratio[-1] < 1)
    (True, True)
    """
    check_choice(reference, "reference", _REFERENCES)
    counts = np.asarray(n_sensors)
    if counts.ndim != 1 or counts.size == 0 or counts.dtype.kind not in "iu":
        raise ValueError(f"n_sensors must be a non-empty sequence of integers; found {n_sensors!r}")
    n_real = _check_realisations(n_realisations)
    grid = _grid(profile, noise, dz, start_depth, end_depth)
    gen = make_rng(rng)
    offsets = [sensor_offsets(int(n), body_length) for n in counts]
    tracks = [
        vehicle_track(
            o, speed=speed, log_period=log_period, start_depth=start_depth, end_depth=end_depth
        )[1]
        for o in offsets
    ]
    zmid = 0.5 * (tracks[0][:, 0] + tracks[0][:, -1])
    j = np.clip(
        np.floor((zmid - grid.z[0]) / (grid.z[1] - grid.z[0]) + 1e-9).astype(np.intp),
        0,
        grid.z.size - 2,
    )
    exact = [grid.tfun(z) for z in tracks]
    nodes = [grid.node(z) for z in tracks]
    biases = [grid.bias(int(n)) for n in counts]
    dzg = grid.z[j + 1] - grid.z[j]
    err_sum = np.zeros((counts.size, zmid.size))
    per = zmid.size * int(counts.max())
    for size in _chunks(n_real, "sensor count", per):
        eps = grid.noise(gen, size)
        ref_field = grid.temperature + (eps if reference == "noisy" else 0.0)
        ref = (ref_field[..., j + 1] - ref_field[..., j]) / dzg
        for c in range(counts.size):
            readings = exact[c] + eps[:, nodes[c]] + biases[c]
            slope = lsq_slope(tracks[c], readings)
            err_sum[c] += np.abs(slope - ref).sum(axis=0)
    error_profile = err_sum / n_real
    e_mean = error_profile.mean(axis=-1)
    return SensorCountResult(
        n_sensors=counts.astype(int),
        spacing=np.array([o[1] - o[0] for o in offsets]),
        e_mean=e_mean,
        e_ratio=e_mean / e_mean[0],
        depth=zmid,
        error_profile=error_profile,
        n_realisations=n_real,
        profile=grid.name,
    )


# --------------------------------------------------------------------------- spacing study
@dataclass(frozen=True)
class SpacingResult:
    """Result of :func:`spacing_error` (thesis fig. 5.7–5.8).

    Attributes
    ----------
    spacings : numpy.ndarray
        Distances between the two sensors [m].
    errors : numpy.ndarray
        Mean of eq. 5.11 over the realisations, for each spacing [°C/m].
    errors_std : numpy.ndarray
        Standard deviation of eq. 5.11 over the realisations [°C/m].
    max_noisy : numpy.ndarray
        Mean maximum of the noisy two-sensor gradient −dT/dz [°C/m].
    max_ideal : float
        Maximum of the ideal gradient −dT/dz [°C/m].
    n_realisations : int
        Number of realisations.
    profile : str
        Name of the profile.
    span : float or None
        Thermocline span of the profile when known [m].
    """

    spacings: FloatArray
    errors: FloatArray
    errors_std: FloatArray
    max_noisy: FloatArray
    max_ideal: float
    n_realisations: int
    profile: str = "profile"
    span: float | None = None

    @property
    def best_spacing(self) -> float:
        """Spacing with the smallest mean error [m]."""
        return float(self.spacings[int(np.argmin(self.errors))])

    def margins(self, level: float) -> tuple[float, float]:
        """How far the spacing can shrink / grow from the best before the error exceeds ``level``.

        The curve is interpolated linearly between spacings; a side that never
        exceeds ``level`` within the studied spacings gives ``inf``.

        Returns
        -------
        (left, right) : tuple of float
            Margins below and above :attr:`best_spacing` [m].
        """
        i = int(np.argmin(self.errors))
        s, e = self.spacings, self.errors

        def reach(idx: range) -> float:
            prev = i
            for k in idx:
                if e[k] > level:
                    f = (level - e[prev]) / (e[k] - e[prev])
                    return abs(s[prev] + f * (s[k] - s[prev]) - s[i])
                prev = k
            return float("inf")

        return reach(range(i - 1, -1, -1)), reach(range(i + 1, s.size))

    def to_dataframe(self):
        """Table of ``error``, ``error_std``, ``max_noisy`` indexed by ``spacing_m`` (pandas)."""
        return _dataframe(
            {"spacing_m": self.spacings},
            {"error": self.errors, "error_std": self.errors_std, "max_noisy": self.max_noisy},
            self._attrs(),
        )

    def to_dataset(self):
        """The curve as an :class:`xarray.Dataset` with dim ``spacing``."""
        import xarray as xr

        unit = "degree_Celsius m-1"
        return xr.Dataset(
            {
                "error": ("spacing", self.errors, {"units": unit, "long_name": "mean of eq. 5.11"}),
                "error_std": ("spacing", self.errors_std, {"units": unit}),
                "max_noisy": ("spacing", self.max_noisy, {"units": unit}),
            },
            coords={"spacing": ("spacing", self.spacings, {"units": "m"})},
            attrs={k: v for k, v in self._attrs().items() if v is not None},
        )

    def _attrs(self) -> dict[str, Any]:
        return {
            "profile": self.profile,
            "span_m": self.span,
            "best_spacing_m": self.best_spacing,
            "max_ideal": self.max_ideal,
            "n_realisations": self.n_realisations,
        }


def thesis_spacings(span: float | None) -> tuple[float, ...]:
    """The thesis's spacing grid for a thermocline span (§5.1.2).

    Profile 2's list (0.25…4.5 m) for spans below 5 m, profile 1's (0.25…7 m)
    otherwise or when the span is unknown.

    Examples
    --------
    >>> thesis_spacings(3.5)[-1], thesis_spacings(6.0)[-1]
    (4.5, 7.0)
    """
    return SPACINGS_PROFILE_2 if span is not None and span < 5.0 else SPACINGS_PROFILE_1


def spacing_error(
    profile: Any,
    spacings: ArrayLike,
    n_realisations: int = 100,
    *,
    noise: Noise = None,
    step: float = 0.15,
    start_depth: float = 30.0,
    end_depth: float = 0.0,
    dz: float = 0.005,
    rng: SeedLike = None,
) -> SpacingResult:
    r"""Mean error of the two-sensor maximum gradient versus sensor spacing (thesis §5.1.2).

    Parameters
    ----------
    profile : AnalyticProfile, callable, Dataset or (depth, temperature)
        The water column (see :func:`ctdkit.sensors.slopes.profile_function`).
    spacings : array_like
        Distances between the two sensors [m] (thesis: :data:`SPACINGS_PROFILE_1`,
        :data:`SPACINGS_PROFILE_2`).
    n_realisations : int, default 100
        Noisy realisations (thesis: 100 per spacing).
    noise : NoiseModel or sequence, optional
        Default :class:`GradientNoise` (eq. 5.4).
    step : float, default 0.15
        Vertical distance between successive positions of the pair [m].  The
        thesis states 15 cm (ch. 5 assumptions); 1 m/s × 15 ms is really 1.5 cm,
        and ``step=0.015`` moves both thesis optima one grid step to the right.
    start_depth, end_depth : float, default 30, 0
        The crossing, upward from 30 m.
    dz : float, default 0.005
        Grid step of the profile and its noise field [m].
    rng : int, Generator or None
        Seed.  The same realisations serve every spacing (common random numbers).

    Returns
    -------
    SpacingResult
        ``errors`` per spacing and ``best_spacing``.

    Notes
    -----
    For each realisation and spacing ``d`` the pair (deepest sensor at
    ``z``, the other at ``z − d``) gives ``G(z) = −(T(z) − T(z−d))/d`` at every
    position; the error is (eq. 5.11)

    .. math:: e = \left|\max_z G_\text{ideal} - \max_z G_\text{noisy}\right|

    where ``max G_ideal`` is the maximum first difference of the ideal profile on
    the grid.  Small spacings amplify the noise (the noisy maximum overshoots by
    ≈ ``0.2·|dT/dz|/d``, eq. 5.3); large ones smooth the peak away.

    Examples
    --------
    >>> from ctdkit.analytic import SigmoidProfile
    >>> r = spacing_error(SigmoidProfile.from_span("tanh", 3.5), [0.25, 1.0, 4.0], 10, rng=0)
    >>> r.best_spacing
    1.0
    """
    d = as_float_array(spacings, "spacings", ndim=1, min_size=1)
    if not np.all(np.isfinite(d) & (d > 0)):
        raise ValueError(f"spacings must be finite and > 0 [m]; found {d.tolist()}")
    n_real = _check_realisations(n_realisations)
    step = check_positive(step, "step")
    grid = _grid(profile, noise, dz, start_depth, end_depth)
    travel = abs(start_depth - end_depth)
    if d.max() > travel:
        raise ValueError(f"spacings must be <= the crossing ({travel:g} m); found {d.max():g}")
    gen = make_rng(rng)
    lo, hi = sorted((float(start_depth), float(end_depth)))
    k = np.arange(int(np.floor((travel - d.min()) / step + 1e-9)) + 1)
    if start_depth > end_depth:  # upward: the deep sensor leads from start_depth
        deep = np.broadcast_to(start_depth - k * step, (d.size, k.size))
        shallow = deep - d[:, None]
    else:  # downward: the shallow sensor leads from start_depth
        shallow = np.broadcast_to(start_depth + k * step, (d.size, k.size))
        deep = shallow + d[:, None]
    valid = (shallow >= lo - 1e-9) & (deep <= hi + 1e-9)
    deep, shallow = np.where(valid, deep, hi), np.where(valid, shallow, lo)
    t_deep, t_shallow = grid.tfun(deep), grid.tfun(shallow)
    n_deep, n_shallow = grid.node(deep), grid.node(shallow)
    b = grid.bias(2)
    max_ideal = float(np.max(-np.diff(grid.temperature) / np.diff(grid.z)))
    errs, maxes = [], []
    for size in _chunks(n_real, "spacing", deep.size):
        eps = grid.noise(gen, size)
        tb = t_deep + eps[:, n_deep] + b[0]  # (r, S, K)
        ts = t_shallow + eps[:, n_shallow] + b[1]
        g = np.where(valid, (ts - tb) / d[:, None], -np.inf)
        gmax = g.max(axis=-1)  # (r, S)
        maxes.append(gmax)
        errs.append(np.abs(max_ideal - gmax))
    err = np.concatenate(errs)
    return SpacingResult(
        spacings=d,
        errors=err.mean(axis=0),
        errors_std=err.std(axis=0),
        max_noisy=np.concatenate(maxes).mean(axis=0),
        max_ideal=max_ideal,
        n_realisations=n_real,
        profile=grid.name,
        span=grid.span,
    )
