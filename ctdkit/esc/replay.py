"""Replay: wire environment, sensors, vehicle, ESC, mission, energy and metrics together.

This is the layer on top of the numpy kernels that builds the field from an
xarray profile (or an analytic profile, a callable, a :class:`Field`), runs the
mission phases through the fast kernel and returns the time series as an
:class:`xarray.Dataset` with the metrics.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from itertools import product
from typing import Any

import numpy as np
import xarray as xr

from ctdkit._typing import SeedLike
from ctdkit._validation import check_choice
from ctdkit.analytic import AnalyticProfile
from ctdkit.esc.config import MISSIONS, ESCConfig, Mission
from ctdkit.esc.environment import (
    Field,
    field_from_analytic,
    field_from_cast,
    field_from_function,
    field_from_profiles,
)
from ctdkit.esc.metrics import ESCMetrics, compute_metrics, first_lock, fraction_within
from ctdkit.esc.mission import (
    STATE_CODES,
    first_reference,
    has_track,
    profile_reference,
    transit_reference,
)
from ctdkit.esc.plant import Plant, S
from ctdkit.esc.recorded import (
    MAX_GRADIENT,
    NO_GRADIENT,
    convergence_note,
    default_time_scale,
    flat_maximum,
    maxima,
    recorded_config,
    recorded_duration,
    second_maximum,
)

__all__ = [
    "ReplayResult",
    "batch_replay",
    "cast_leg",
    "field_from_dataset",
    "make_field",
    "prime_highpass",
    "replay",
    "reachable_truth",
    "resolve_defaults",
    "scaled_field",
]

#: Default interval of the stored series [s] (25 001 samples for 2500 s).
RECORD_DT = 0.1


@dataclass(frozen=True)
class ReplayResult:
    """Result of :func:`replay`.

    Attributes
    ----------
    series : xarray.Dataset
        Time series along ``time`` [s]: ``z`` (vehicle CM depth), ``zref``,
        ``z_hat``, ``z_hat_maf`` [m], ``y`` (measured gradient) [°C/m], ``F``
        (thrust force, positive down) [N], ``P`` (thruster power) [W],
        ``state`` (mission state, see ``attrs['state_codes']``), ``hpf`` (high-pass
        output) and ``xi`` (demodulated signal) [°C/m] of the ESC (0 before it
        starts), and the truth
        ``z_true`` [m] and ``max_gradient_true`` [°C/m].
    metrics : ESCMetrics
        Summary numbers.
    profiles : xarray.Dataset or None
        The samples of the mission's four profiles (``time``, ``z``,
        ``temperature`` at the CM, ``y``) — the input of a thermocline fit
        (e.g. ``ctdkit.fit_thermocline(result.profiles_as_cast())`` once it exists).
    field : Field
        The tabulated environment.
    config : ESCConfig
        The parameters used.
    mission : str
        The mission run.
    start_depth : float or None
        The start depth given (None: the mission's default).
    time_scale : float
        How many times faster than recorded a T(z, t) was replayed.
    """

    series: xr.Dataset
    metrics: ESCMetrics
    profiles: xr.Dataset | None
    field: Field
    config: ESCConfig
    mission: str = "esc"
    start_depth: float | None = None
    time_scale: float = 1.0

    @property
    def converged(self) -> bool:
        """True when Ẑ_MAF settled within 0.5 m of a true maximum (``t_converge_s`` is set).

        Never on a field without a gradient (below 1e-4 °C/m: nothing to track)
        nor on one whose largest gradient exceeds
        :data:`~ctdkit.esc.recorded.MAX_GRADIENT` (20 °C/m: a failed sensor).
        """
        return self.metrics.t_converge_s is not None and bool(
            NO_GRADIENT < self.metrics.max_gradient_true <= MAX_GRADIENT
        )

    def summary(self) -> dict[str, Any]:
        """The numbers of ``ctdkit replay --json``: metrics, maxima, convergence and the config.

        Keys: every :class:`ESCMetrics` field (errors against the moving truth
        of a time-varying field), ``t_first_lock_s`` (start of the first 30 s
        with Ẑ_MAF within 1 m of the truth), ``fraction_within_1m`` (of the
        vehicle, after that lock), ``converged``, ``z_true_global``
        and ``z_true_local`` (the largest maximum of the measured gradient
        within the limits, and the local maximum nearest to the final Ẑ_MAF:
        equal when the tracker holds the global one), ``maximum_held``
        (``'global'`` or ``'local'``), ``z_true_second`` and ``second_fraction``
        (the largest other local maximum more than 1 m away and its gradient
        over the global one, None when there is none; from
        :data:`~ctdkit.esc.recorded.NEAR_EQUAL` (0.8) on, which step is "the"
        maximum depends on the scale it is measured at), ``z_true_flat``
        (``[top, bottom]`` [m] of the layer over which the largest gradient is
        flat when wider than 2 A2 — a sparse cast's segment between two
        levels, :func:`~ctdkit.esc.recorded.flat_maximum` — else None),
        ``note`` (why it did not settle, or None), ``mission`` and ``config``
        (every ESCConfig parameter, the mission, duration and start depth).
        """
        m, s = self.metrics, self.series
        t = s["time"].values
        z_g, _, z_l, _ = maxima(self.field, self.config, m.z_hat_maf_final, float(t[-1]))
        z_2, f_2 = second_maximum(self.field, self.config, float(t[-1]))
        flat = flat_maximum(self.field, self.config, float(t[-1]))
        esc = s["state"].values == STATE_CODES["esc"]
        lock = first_lock(t[esc], s["z_hat_maf"].values[esc], s["z_true"].values[esc])
        return {
            **m.to_dict(),
            "t_first_lock_s": lock,
            "fraction_within_1m": fraction_within(t, s["z"].values, s["z_true"].values, lock),
            "converged": self.converged,
            "z_true_global": z_g,
            "z_true_local": z_l,
            "maximum_held": "global" if z_l == z_g else "local",
            "z_true_second": None if math.isnan(z_2) else z_2,
            "second_fraction": None if math.isnan(f_2) else f_2,
            "z_true_flat": None if flat is None else list(flat),
            "note": convergence_note(self),
            "mission": self.mission,
            "config": {
                **self.config.to_dict(),
                "kp": self.config.kp,
                "omega_h": self.config.cutoff,
                "mission": self.mission,
                "duration": m.duration_s,
                "start_depth": self.start_depth,
                "time_scale": self.time_scale,
            },
        }

    def profiles_as_cast(self) -> xr.Dataset | None:
        """The four profiles as a raw ctdkit cast (dim ``sample``; depth, temperature, time).

        This is the hook for the thermocline fit: pass it to any function that
        takes a raw cast.
        """
        if self.profiles is None:
            return None
        from ctdkit.profile import make_profile

        p = self.profiles
        return make_profile(
            temperature=p["temperature"].values,
            depth=p["z"].values,
            extra={"elapsed_time": p["time"].values},
            attrs={"instrument": "ctdkit ESC replay (simulated profiler)"},
        )


def _z_range(config: ESCConfig) -> tuple[float, float]:
    return (min(0.0, config.z_top - config.dist) - 1.0, config.z_bottom + config.dist + 1.0)


def field_from_dataset(
    ds: xr.Dataset, *, leg: str = "down", time_varying: bool = False, spacing: float = 0.5
) -> Field:
    """Environment from a ctdkit profile Dataset.

    * binned cast (dim ``depth``; irregular levels are interpolated linearly
      onto a regular grid of their smallest spacing): used as is (a ``cast`` dim with
      ``elapsed_time`` or ``time`` per cast gives T(z, t) when ``time_varying``
      — a thermistor chain, a series of casts; otherwise the first cast);
    * raw cast (dim ``sample``): the first ``leg`` ('down' or 'up') leg, binned
      at ``spacing`` [m]; with ``time_varying`` every leg of
      :func:`ctdkit.split_legs` becomes a profile at its mid-time (a glider
      or AUV yo-yo log; numeric or datetime ``time``).

    Bad records are skipped with one :class:`~ctdkit.exceptions.ImplausibleValueWarning`
    that counts them: samples with depth and temperature both exactly 0 or a
    time at the 1970 epoch (placeholders of loggers), profiles (chain times,
    casts, legs) with fewer than two finite temperatures, and repeated times.

    Examples
    --------
    >>> import pandas as pd
    >>> from ctdkit.profile import make_profile
    >>> z = np.r_[np.linspace(0, 20, 41), np.linspace(20, 0, 41)]
    >>> t = pd.date_range("2024-06-01", periods=z.size, freq="10s").values
    >>> ds = make_profile(depth=z, temperature=20 - np.tanh(z - 10), extra={"time": t})
    >>> field_from_dataset(ds, time_varying=True).times[[0, -1]].tolist()   # legs' mid-times
    [0.0, 410.0]
    """
    from ctdkit.profile import vertical_dim

    check_choice(leg, "leg", ("down", "up"))
    name = str(ds.attrs.get("profile_name", ds.attrs.get("source_file", "dataset")))
    if vertical_dim(ds) == "depth":
        return _binned_field(ds, name, time_varying)
    if "cast" in ds.dims:
        if time_varying:  # a stack of raw casts: bin each, one profile per cast
            return _stacked_casts_field(ds, name, spacing)
        ds = ds.isel(cast=0)
    if not time_varying:
        one = cast_leg(ds, leg)
        return field_from_cast(
            one["depth"].values,
            one["temperature"].values,
            spacing=spacing,
            name=f"{name} ({leg} leg)",
        )
    return _yoyo_field(ds, name, spacing)


def cast_leg(ds: xr.Dataset, leg: str = "down") -> xr.Dataset:
    """The samples of a raw cast (dim ``sample``) that a static replay bins.

    For ``leg='down'``: the down profile :func:`ctdkit.prepare` keeps (its QC
    flags applied), when ``prepare`` recognises a raw cast and keeps at least
    two samples; otherwise (and for ``'up'``) the first such leg of
    :func:`~ctdkit.profile.select_leg`.  A reference computed on the cast (the
    benchmark's 1 m-binned maximum) must use these samples: a glider file's
    prepared down profile need not be its first leg.

    Examples
    --------
    >>> from ctdkit.profile import make_profile
    >>> z = np.r_[np.linspace(0, 20, 41), np.linspace(20, 0, 41)]
    >>> cast_leg(make_profile(depth=z, temperature=20 - np.tanh(z - 10)))["depth"].size
    40
    """
    from ctdkit.profile import select_leg

    check_choice(leg, "leg", ("down", "up"))
    if leg == "down":
        from ctdkit.qc.dataset import apply_flags
        from ctdkit.qc.prepare import prepare
        from ctdkit.qc.rules import PREPARE_FLAG

        prepared = prepare(ds)
        if PREPARE_FLAG in prepared.variables:
            kept = apply_flags(prepared)
            good = np.flatnonzero(
                np.isfinite(kept["depth"].values) & np.isfinite(kept["temperature"].values)
            )
            if good.size >= 2:
                return kept.isel(sample=good)
    return select_leg(ds, leg)


def _warn_skipped(name: str, n: int, what: str) -> None:
    if n:
        from ctdkit.exceptions import ImplausibleValueWarning

        warnings.warn(f"{name}: skipped {n} {what}", ImplausibleValueWarning, stacklevel=4)


def _good_rows(times: np.ndarray, temp: np.ndarray, name: str) -> np.ndarray:
    """Indices of the profiles to keep, in time order (≥ 2 finite values, one per time)."""
    finite = np.isfinite(temp).sum(axis=-1) >= 2
    ok_t = np.isfinite(times)
    _warn_skipped(name, int((~finite & ok_t).sum()), "profiles with fewer than 2 finite "
                  f"temperatures (all-NaN) of {times.size}")  # fmt: skip
    _warn_skipped(name, int((~ok_t).sum()), "profiles without a valid time (NaT or epoch 1970)")
    keep = np.flatnonzero(finite & ok_t)
    keep = keep[np.argsort(times[keep], kind="stable")]
    dup = np.r_[False, np.diff(times[keep]) <= 0]
    _warn_skipped(name, int(dup.sum()), "profiles with a repeated time")
    return keep[~dup]


def _binned_field(ds: xr.Dataset, name: str, time_varying: bool) -> Field:
    z = np.asarray(ds["depth"].values, dtype=float)
    temp = np.atleast_2d(np.asarray(ds["temperature"].values, dtype=float))
    if temp.shape[0] > 1 and time_varying:
        times = _cast_times(ds)
        keep = _good_rows(times, temp, name)
        if keep.size == 0:
            raise ValueError(f"{name}: no profile with 2 finite temperatures and a valid time")
        times, temp = times[keep] - times[keep[0]], temp[keep]
    else:
        temp = temp[:1]
    step = np.diff(z)
    if not np.allclose(step, step[0]):  # irregular levels (thermistor chain): regrid
        grid = np.arange(z[0], z[-1] + step.min() / 2, step.min())
        rows = []
        for r in temp:
            ok = np.isfinite(r)
            rows.append(
                np.interp(grid, z[ok], r[ok]) if ok.sum() >= 2 else np.full(grid.size, np.nan)
            )
        temp, z = np.stack(rows), grid
    if temp.shape[0] == 1:
        return field_from_profiles([0.0], z, temp, name=name)
    return field_from_profiles(times, z, temp, name=name)


def _stacked_casts_field(ds: xr.Dataset, name: str, spacing: float) -> Field:
    from ctdkit.profile import bin_average

    b = bin_average(ds, spacing, variables=["temperature"])
    temp = np.asarray(b["temperature"].values, dtype=float)
    times = _cast_times(ds)
    keep = _good_rows(times, temp, name)
    return field_from_profiles(
        times[keep] - times[keep[0]],
        np.asarray(b["depth"].values, float),
        temp[keep],
        name=f"{name} ({keep.size} casts)",
    )


def _bad_samples(ds: xr.Dataset, t: np.ndarray) -> np.ndarray:
    """Placeholder records: depth and temperature both exactly 0, or a time at the 1970 epoch."""
    z = np.asarray(ds["depth"].values, dtype=float)
    temp = np.asarray(ds["temperature"].values, dtype=float)
    bad = (z == 0.0) & (temp == 0.0)
    return bad | ~np.isfinite(t)


def _yoyo_field(ds: xr.Dataset, name: str, spacing: float) -> Field:
    from ctdkit.profile import bin_average, split_legs

    if "time" not in ds:
        raise ValueError(
            f"time_varying needs a 'time' variable in the cast {name!r} (numeric seconds or "
            "datetimes; map a column with --var time=COLUMN)"
        )
    t = _seconds(ds["time"].values)
    bad = _bad_samples(ds, t)
    _warn_skipped(name, int(bad.sum()), "bad records (all-zero, or a time at epoch 1970)")
    if bad.any():
        ds = ds.isel(sample=np.flatnonzero(~bad))
        t = t[~bad]
    legs = split_legs(ds)
    lab = legs["leg"].values
    n = int(legs.sizes["legs"])
    if n < 1:
        raise ValueError(f"no legs found in {name!r}")
    z = np.asarray(ds["depth"].values, dtype=float)
    lo, hi = np.nanmin(z[lab >= 0]), np.nanmax(z[lab >= 0])
    start = np.floor(lo / spacing) * spacing
    stop = (np.floor(hi / spacing) + 1) * spacing
    rows, times = [], []
    grid = np.zeros(0)
    for k in range(n):
        sel = lab == k
        b = bin_average(
            ds.isel(sample=np.flatnonzero(sel)),
            spacing,
            start=start,
            stop=stop,
            variables=["temperature"],
        )
        rows.append(np.asarray(b["temperature"].values, dtype=float))
        times.append(0.5 * (np.nanmin(t[sel]) + np.nanmax(t[sel])))
        grid = np.asarray(b["depth"].values, dtype=float)
    temp, times_arr = np.stack(rows), np.asarray(times)
    keep = _good_rows(times_arr, temp, name)
    if keep.size == 0:
        raise ValueError(f"{name}: no leg with 2 finite binned temperatures")
    return field_from_profiles(
        times_arr[keep] - times_arr[keep[0]], grid, temp[keep], name=f"{name} ({keep.size} legs)"
    )


def _seconds(values: np.ndarray) -> np.ndarray:
    """Times as float seconds: datetimes since the first valid one; 1970-epoch placeholders → NaN.

    Numeric times are taken as seconds; when they look like Unix times (median
    after 1973) values before 1973 are placeholders (NaN).
    """
    v = np.asarray(values)
    if np.issubdtype(v.dtype, np.datetime64):
        ns = v.astype("datetime64[ns]")
        bad = np.isnat(ns) | (ns < np.datetime64("1971-01-01"))
        out = np.full(v.shape, np.nan)
        if (~bad).any():
            out[~bad] = (ns[~bad] - ns[~bad][0]).astype("timedelta64[ns]").astype(float) / 1e9
        return out
    out = v.astype(float)
    finite = np.isfinite(out)
    if finite.any() and np.median(out[finite]) > 1e8:
        out = np.where(out < 1e8, np.nan, out)
    return out


def _cast_times(ds: xr.Dataset) -> np.ndarray:
    """Time of each cast [s] (NaN where it has none); the first valid one is the origin."""
    for name in ("elapsed_time", "time"):
        if name in ds.variables and ds[name].dims == ("cast",):
            return _seconds(ds[name].values)
    if "time" in ds.variables and ds["time"].dims[0] == "cast" and ds["time"].ndim == 2:
        v = ds["time"].values
        if np.issubdtype(v.dtype, np.datetime64):
            fill = np.datetime64("NaT")
            first = np.array([r[~np.isnat(r)][0] if (~np.isnat(r)).any() else fill for r in v])
        else:
            first = np.array([r[np.isfinite(r)][0] if np.isfinite(r).any() else np.nan for r in v])
        return _seconds(first)
    raise ValueError("time_varying needs 'elapsed_time' or 'time' along 'cast' in the Dataset")


def make_field(
    source: Any,
    config: ESCConfig,
    *,
    duration: float = 2500.0,
    leg: str = "down",
    time_varying: bool = False,
) -> Field:
    """Build the environment from any supported ``source`` (see :func:`replay`).

    ``config.z_bottom`` is bounded first (``max_depth_m`` of :mod:`ctdkit.limits`):
    every replay, batch and tracker builds its field here, before anything is allocated.
    """
    from ctdkit.limits import check_limit

    check_limit("max_depth_m", config.z_bottom, "z_bottom [m]")
    if isinstance(source, Field):
        return source
    if isinstance(source, str):
        from ctdkit import datasets

        source = datasets.analytic(source)
    if isinstance(source, AnalyticProfile):
        dur = max(duration, float(getattr(source, "duration", 0.0)))
        return field_from_analytic(source, _z_range(config), duration=dur)
    if isinstance(source, xr.Dataset):
        return field_from_dataset(source, leg=leg, time_varying=time_varying)
    if callable(source):
        return field_from_function(source, _z_range(config))
    raise TypeError(
        "source must be a built-in profile name, an AnalyticProfile, a Field, a callable T(z) "
        f"or a ctdkit profile Dataset; found {type(source).__name__}"
    )


def replay(
    source: Any,
    config: ESCConfig | None = None,
    *,
    duration: float | None = None,
    start_depth: float | None = None,
    mission: Mission | None = None,
    leg: str = "down",
    time_varying: bool = False,
    rng: SeedLike = None,
    record_dt: float = RECORD_DT,
    fast: bool = True,
    time_scale: float | None = None,
) -> ReplayResult:
    """Replay ESC tracking of the maximum gradient through a temperature field.

    Parameters
    ----------
    source : str, AnalyticProfile, Field, callable or xarray.Dataset
        The environment: a built-in name (``ctdkit.datasets.names()``), an
        analytic profile, a tabulated :class:`Field`, a callable ``T(z)`` or a
        ctdkit cast (see :func:`field_from_dataset`).
    config : ESCConfig, optional
        Parameters; default table 6.3 for synthetic sources, and for recorded
        data (a Dataset, or a :class:`Field` with ``recorded=True``)
        :func:`ctdkit.esc.recorded.recorded_config`: the thesis's real-data
        gains (A1 0.1, A2 1.25, K_ζ 3, §7.3), the first ESC reference at the
        largest measured gradient and the limits of the data's useful range.
    duration : float, optional
        Simulated time [s]; default 2500, and for recorded data with the
        default mission the four profiles + 1500 s
        (:func:`~ctdkit.esc.recorded.recorded_duration`).
    start_depth : float, optional
        Depth where the vehicle starts (``esc``) or the first ESC reference
        (``profiles-surface-esc``; default the ``start_fraction`` rule) [m];
        default ``z_top`` for ``esc``.  Clipped to ``[z_top, z_bottom]``; NaN
        or inf raises ValueError.
    mission : {'esc', 'profiles-then-esc', 'profiles-surface-esc'}, optional
        Mission logic of thesis fig. 3.5 (see :mod:`ctdkit.esc.mission`);
        default ``'esc'``, and ``'profiles-surface-esc'`` for recorded data
        unless a ``start_depth`` is given.
    leg : {'down', 'up'}
        Leg of a raw cast to use.
    time_varying : bool
        Use every leg/cast of a Dataset as T(z, t).
    rng : int or numpy.random.Generator, optional
        Seed of the sensor noise (``config.noise``).
    record_dt : float, default 0.1
        Interval of the stored series [s] (a multiple of ``config.dt``).
    fast : bool, default True
        Use the compiled kernel (False: the same code interpreted; slow).
    time_scale : float, optional
        Replay a time-varying field this many times faster than recorded;
        default 1, and for a recorded T(z, t) longer than a day its span / 1 day
        (:func:`~ctdkit.esc.recorded.default_time_scale`).  The duration of
        a recorded T(z, t) defaults to its (scaled) span, at least 2500 s.

    Returns
    -------
    ReplayResult

    Examples
    --------
    >>> r = replay("thesis-parabola", ESCConfig(dt=0.01), duration=2500)
    >>> round(r.metrics.z_hat_maf_final, 1), round(r.metrics.gradient_final, 3)
    (15.0, 0.224)
    """
    base = ESCConfig() if config is None else config
    field = make_field(
        source, base, duration=2500.0 if duration is None else duration, leg=leg,
        time_varying=time_varying,
    )  # fmt: skip
    field, time_scale = scaled_field(field, time_scale)
    if mission is None and start_depth is not None:
        mission = "esc"  # a start depth given: ESC from there (the thesis's §7.3 runs)
    config, mission_name, duration = resolve_defaults(field, config, mission, duration)
    field = reachable_truth(field, config)
    run, profiles = _run_mission(
        field, config, duration, start_depth, mission_name, rng, record_dt, fast
    )
    series = _series(run.out[:, : run.row], field, config)
    return ReplayResult(
        series,
        _metrics(run, field, config, duration),
        profiles,
        field,
        config,
        mission_name,
        start_depth,
        float(time_scale),
    )


def scaled_field(field: Field, time_scale: float | None = None) -> tuple[Field, float]:
    """``field`` replayed ``time_scale`` times faster (default: 1, a recorded T(z, t) ≤ 1 day/day).

    Examples
    --------
    >>> from ctdkit.esc import field_from_profiles
    >>> f = field_from_profiles([0, 10 * 86400.0], [0.0, 1.0], [[20, 19], [21, 19]])
    >>> float(scaled_field(f)[0].times[-1]), scaled_field(f)[1]
    (86400.0, 10.0)
    """
    if time_scale is None:
        time_scale = default_time_scale(field) if field.recorded and field.time_varying else 1.0
    return field.rescaled(time_scale), float(time_scale)


def reachable_truth(field: Field, config: ESCConfig) -> Field:
    """A recorded field with its truth taken within the mission limits (others unchanged)."""
    return field.truth_within(config.z_top, config.z_bottom) if field.recorded else field


def resolve_defaults(
    field: Field, config: ESCConfig | None, mission: str | None, duration: float | None
) -> tuple[ESCConfig, str, float]:
    """The configuration, mission and duration a replay of ``field`` uses when not given.

    Synthetic fields: table 6.3, ``'esc'``, 2500 s.  Recorded fields
    (``field.recorded``): :func:`~ctdkit.esc.recorded.recorded_config`,
    ``'profiles-surface-esc'`` and
    :func:`~ctdkit.esc.recorded.recorded_duration` (2500 s for ``'esc'``;
    a time-varying record: its span, at least 2500 s).

    Examples
    --------
    >>> from ctdkit.esc import make_field
    >>> field = make_field("gaussian", ESCConfig())
    >>> cfg, mission, duration = resolve_defaults(field, None, None, None)
    >>> cfg == ESCConfig(), mission, duration
    (True, 'esc', 2500.0)
    """
    recorded = bool(getattr(field, "recorded", False))
    if config is None:
        config = recorded_config(field) if recorded else ESCConfig()
    if mission is None:
        mission = "profiles-surface-esc" if recorded else "esc"
    if duration is None:
        duration = recorded_duration(config) if recorded and mission != "esc" else 2500.0
        if recorded and field.time_varying:
            duration = max(2500.0, float(field.times[-1]))
    return config, mission, float(duration)


def _metrics(run: Plant, field: Field, config: ESCConfig, duration: float) -> ESCMetrics:
    out = run.out[:, : run.row]
    zt, gt = field.truth(out[0])
    return compute_metrics(
        out[0],
        out[3],
        out[4],
        out[5],
        zt,
        gt,
        out[8] == STATE_CODES["esc"],
        period=config.period,
        crossings=run.crossings,
        energy=run.energy,
        duration=float(duration),
    )


def _run_mission(
    field: Field,
    config: ESCConfig,
    duration: float,
    start_depth: float | None,
    mission: str,
    rng: SeedLike,
    record_dt: float,
    fast: bool,
) -> tuple[Plant, xr.Dataset | None]:
    """Run the mission phases of fig. 3.5 through the kernel."""
    check_choice(mission, "mission", MISSIONS)
    if not duration > 0 or not np.isfinite(duration):
        raise ValueError(f"duration must be finite and > 0 [s]; found {duration!r}")
    from ctdkit.limits import check_limit

    dt = config.dt
    check_limit("max_replay_steps", duration / dt, f"duration {duration:.10g} s / dt {dt:g} s")
    n_total = int(round(duration / dt))
    stride = max(1, int(round(record_dt / dt)))
    if start_depth is not None and not np.isfinite(float(start_depth)):
        raise ValueError(f"start_depth must be a finite depth [m]; found {start_depth!r}")
    if mission == "esc":
        z_start = config.z_top if start_depth is None else float(start_depth)
    else:
        z_start = config.z_top
    z_start = float(np.clip(z_start, config.z_top, config.z_bottom))
    run = Plant(field, config, n_total, z_start, rng=rng, stride=stride, fast=fast)
    profiles = None
    if mission != "esc":
        ref = profile_reference(z_start, config.z_top, config.z_bottom, config.profile_speed, dt)
        a, b = run.run(ref.size, ref, STATE_CODES["profiling"])
        profiles = _profiles_dataset(run.out[:, a:b], field)
        if mission == "profiles-surface-esc" and run.remaining > 0:
            if start_depth is None:
                target = first_reference(
                    profiles["z"].values, profiles["y"].values, config.start_fraction
                )
            else:
                target = float(start_depth)
            target = float(np.clip(target, config.z_top, config.z_bottom))
            tr = transit_reference(run.vs[0], target, config.profile_speed, dt)
            run.run(tr.size, tr, STATE_CODES["transit"])
        run.restart_esc(run.vs[0])
        prime_highpass(run)
    t_end = duration if config.mission_time is None else min(duration, config.mission_time)
    esc_steps = int(round(t_end / dt)) - run.k
    a, b = run.run(esc_steps, None, STATE_CODES["esc"])
    if run.remaining > 0:
        out = run.out
        track = has_track(out[0, a:b], out[4, a:b], 3 * config.period, config.track_tolerance)
        if track:
            run.run(run.remaining, None, STATE_CODES["esc"])
        else:
            tr = transit_reference(run.vs[0], config.z_top, config.profile_speed, dt)
            tr = np.concatenate([tr, np.full(max(run.remaining - tr.size, 0), config.z_top)])
            run.run(run.remaining, tr, STATE_CODES["surfacing"])
    return run, profiles


def prime_highpass(run: Plant) -> None:
    """Start a restarted ESC's high-pass filter settled on the gradient measured now.

    After the profiles and the transit the ESC restarts where the vehicle
    holds; with the filter state at zero the measured gradient y₀ enters as a
    step, whose decaying response demodulated by A1 sin ωt moves Ẑ by
    ≈ K_ζ A1 y₀ ω/(ω² + ω_h²) (0.8 m on a 0.56 °C/m plateau, §7.3 gains) with
    no gradient to climb.  The filter state x of ``hp = y − ω_h x``
    (:data:`ctdkit.esc.plant.S` ``.HPX``) is set to its steady value y₀/ω_h,
    so a constant gradient gives ``hp = 0``.  Synthetic replays
    (``mission='esc'``) start at rest as in ch. 6.
    """
    y0 = float(run.out[5, run.row - 1]) if run.row > 0 else 0.0
    if np.isfinite(y0):
        run.ctrl.state[S.HPX] = y0 / run.config.cutoff


_SERIES = (
    ("z", "m", "Depth of the vehicle's centre of mass"),
    ("zref", "m", "Depth reference sat(z_hat + A2 sin wt)"),
    ("z_hat", "m", "ESC estimate of the depth of maximum gradient"),
    ("z_hat_maf", "m", "Moving average of z_hat over one perturbation period"),
    ("y", "degree_Celsius m-1", "Measured gradient -(T2-T1)/(Z2-Z1)"),
    ("F", "N", "Thrust force (positive downward)"),
    ("P", "W", "Electrical power of the four T100 thrusters"),
    ("state", "1", "Mission state"),
    ("hpf", "degree_Celsius m-1", "High-pass filter output s/(s+omega_h) of y"),
    ("xi", "degree_Celsius m-1", "Demodulated signal A1 sin(wt - phi) times the HPF output"),
)


def _series(out: np.ndarray, field: Field, config: ESCConfig) -> xr.Dataset:
    t = out[0].copy()
    zt, gt = field.truth(t)
    data = {}
    for i, (name, units, long) in enumerate(_SERIES, start=1):
        values = out[i].astype(np.int8) if name == "state" else out[i].copy()
        data[name] = (("time",), values, {"units": units, "long_name": long})
    data["z_true"] = (("time",), zt, {"units": "m", "long_name": "True depth of max gradient"})
    data["max_gradient_true"] = (
        ("time",),
        gt,
        {"units": "degree_Celsius m-1", "long_name": "True maximum gradient"},
    )
    ds = xr.Dataset(data, coords={"time": ("time", t, {"units": "s"})})
    ds.attrs = {
        "title": "ctdkit ESC replay",
        "field": field.name,
        "state_codes": ", ".join(f"{v}={k}" for k, v in STATE_CODES.items()),
        **{
            f"config_{k}": (v if v is not None else "none")
            for k, v in config.to_dict().items()
            if not isinstance(v, bool)
        },
        "config_maf_feedback": int(config.maf_feedback),
    }
    return ds


def _profiles_dataset(out: np.ndarray, field: Field) -> xr.Dataset:
    t, z = out[0].copy(), out[1].copy()
    return xr.Dataset(
        {
            "z": (("sample",), z, {"units": "m"}),
            "temperature": (("sample",), field(z, t), {"units": "degree_Celsius"}),
            "y": (("sample",), out[5].copy(), {"units": "degree_Celsius m-1"}),
            "time": (("sample",), t, {"units": "s"}),
        },
        attrs={"title": "the four mission profiles (fig. 3.5)"},
    )


def _configs(base: ESCConfig, params: Mapping[str, Iterable[float]] | Sequence[ESCConfig]):
    if isinstance(params, Mapping):
        names = list(params)
        valid = {f.name for f in fields(ESCConfig)}
        for n in names:
            if n not in valid:
                raise ValueError(f"unknown ESCConfig parameter {n!r}; choose from {sorted(valid)}")
        grid = list(product(*(list(params[n]) for n in names)))
        return [base.replace(**dict(zip(names, g, strict=True))) for g in grid]
    return list(params)


def batch_replay(
    source: Any,
    params: Mapping[str, Iterable[float]] | Sequence[ESCConfig],
    config: ESCConfig | None = None,
    *,
    duration: float = 2500.0,
    start_depth: float | None = None,
    mission: Mission = "esc",
    progress: bool = True,
    record_dt: float = 1.0,
    workers: int | None = None,
) -> xr.Dataset:
    """Replay many parameter sets; return their metrics along a ``run`` dimension.

    Parameters
    ----------
    params : mapping of name → values, or sequence of ESCConfig
        A grid (every combination of the values, e.g.
        ``{"a1": [...], "a2": [...], "k_zeta": [...], "omega": [...]}``) or explicit configs.
    config : ESCConfig, optional
        Base configuration of a grid (default table 6.3).
    progress : bool, default True
        Show a tqdm progress bar.
    workers : int, optional
        Threads running replays at once (the compiled kernel releases the GIL);
        default: the number of CPUs.

    Examples
    --------
    >>> ds = batch_replay("thesis-parabola", {"a1": [0.5, 1.0]}, ESCConfig(dt=0.01),
    ...                   duration=200, progress=False)
    >>> ds.sizes["run"], bool((ds["crossings"] >= 0).all())
    (2, True)
    """
    from tqdm.auto import tqdm

    base = ESCConfig() if config is None else config
    configs = _configs(base, params)
    field = make_field(source, base, duration=duration)
    rows = []
    for cfg in tqdm(configs, disable=not progress, desc="ESC replays"):
        r = replay(
            field,
            cfg,
            duration=duration,
            start_depth=start_depth,
            mission=mission,
            record_dt=record_dt,
        )
        rows.append(r.metrics.to_dict())
    data: dict[str, Any] = {}
    for key in rows[0] if rows else ():
        vals = [np.nan if row[key] is None else row[key] for row in rows]
        data[key] = (("run",), np.asarray(vals, dtype=float))
    for f in ("a1", "a2", "k_zeta", "omega", "phi", "k_pid", "dt"):
        data[f] = (("run",), np.array([getattr(c, f) for c in configs], dtype=float))
    return xr.Dataset(data, attrs={"field": field.name})
