r"""Closed-loop simulation of any tracker with the ESC replay's vehicle, sensors and energy.

:func:`track` runs a :class:`~ctdkit.trackers.base.Tracker` through the one
closed loop of ctdkit, :class:`ctdkit.esc.Plant`: the environment of
:func:`ctdkit.esc.make_field`, the sensors of ``ESCConfig.sensor_weights`` (two
at ±``dist`` from the centre of mass: y = −(T2 − T1)/(Z2 − Z1); optional
Gaussian noise on each), the exact ZOH closed loop of
G(s) = 0.086/(s(s + 0.1029)) with the PD controller, the T100 power model
:func:`ctdkit.esc.power` and the convergence metrics of
:func:`ctdkit.esc.metrics.compute_metrics`.  The depth reference comes from
the tracker's :meth:`~Tracker.step`, called every ``sample_dt`` (0.1 s; the
compiled plant runs at Δt in between, the reference ramped linearly); with
:class:`ThesisESC` the compiled ESC update runs at every Δt and the result
equals ``ctdkit.esc.replay`` with ``mission='esc'``.  The other built-in
trackers (the exact classes of :data:`ctdkit.trackers.kernels.KINDS`) run
compiled in the same loop (:func:`ctdkit.trackers.kernels.run_tracker`, the
same trajectories as their Python ``step``); any other tracker, a user's
subclass included, has its Python ``step`` called from the loop here.

Metrics (:class:`TrackMetrics`) use each tracker's own estimate of the depth
of the maximum gradient (Ẑ_MAF for the thesis ESC, Ẑ for :class:`NewtonESC`,
the depth of the last binned-gradient peak for the yo-yo trackers) for the
convergence time, the first lock and the RMS error, and the vehicle depth for
``fraction_within_1m`` and the crossings; on a time-varying field every error
is taken against the moving truth (the max-gradient depth at that time).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import xarray as xr

from ctdkit._typing import SeedLike
from ctdkit.esc import ESCConfig, ESCController, Field, make_field
from ctdkit.esc.metrics import LOCK_TIME, compute_metrics, first_lock, fraction_within
from ctdkit.esc.mission import STATE_CODES
from ctdkit.esc.plant import Y_NEXT, Plant
from ctdkit.esc.replay import reachable_truth, scaled_field
from ctdkit.trackers.base import Tracker
from ctdkit.trackers.kernels import new_state, pack, run_tracker, unpack

__all__ = [
    "LOCK_TIME",
    "ROW_KEYS",
    "SAMPLE_DT",
    "ThesisESC",
    "TrackMetrics",
    "TrackResult",
    "first_lock",
    "track",
]

#: Default interval between two calls of a tracker's ``step`` [s] (10 Hz sensors).
SAMPLE_DT = 0.1
ESC_CODE = STATE_CODES["esc"]

#: Keys of one comparison row (``ctdkit compare --json``), in order.
ROW_KEYS = (
    "tracker",
    "t_converge_s",
    "fraction_within_1m",
    "rms_error_m",
    "crossings",
    "energy_J",
    "energy_per_crossing_J",
    "t_first_lock_s",
)


class ThesisESC(Tracker):
    """The thesis ESC (ch. 6, fig. 6.24) as a tracker: :class:`ctdkit.esc.ESCController`.

    Parameters
    ----------
    config : ESCConfig, optional
        Gains, amplitudes, limits and step Δt (default thesis table 6.3); the
        tracker must be stepped every ``config.dt`` seconds.

    Notes
    -----
    Starts tracking at once (mission ``'esc'``) with Ẑ at the start depth;
    :attr:`estimate` is Ẑ_MAF.  :func:`track` runs it through the compiled
    ESC update of :class:`ctdkit.esc.Plant` (the numbers of
    :func:`ctdkit.esc.replay`); :meth:`step` is the same update, one sample
    at a time, for a vehicle's own loop.

    Examples
    --------
    >>> trk = ThesisESC(ESCConfig(dt=0.01))
    >>> trk.reset(0.0, 10.0)
    >>> trk.step(0.0, 10.0, 0.2), trk.estimate
    (10.0, 10.0)
    """

    name = "esc"

    def __init__(self, config: ESCConfig | None = None) -> None:
        self.config = ESCConfig() if config is None else config
        self.z_top, self.z_bottom = self.config.z_top, self.config.z_bottom

    def reset(self, t: float, z: float) -> None:  # noqa: D102
        self.controller = ESCController(self.config, z, t_start=t)
        self.estimate = self.controller.z_hat_maf
        self.mode = "esc"

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        ref = self.controller.step(y, t)
        self.estimate = self.controller.z_hat_maf
        return ref


@dataclass(frozen=True)
class TrackMetrics:
    """How well a tracker followed the maximum gradient (one row of ``ctdkit compare``).

    Attributes
    ----------
    tracker : str
        Tracker name.
    t_converge_s : float or None
        First time after which the tracker's estimate stays within 0.5 m of
        the true max-gradient depth to the end [s] (None: never).
    fraction_within_1m : float or None
        Fraction of the time after the first lock (``t_first_lock_s``) the
        *vehicle* spent within 1 m of the true max-gradient depth (None: never
        locked).
    rms_error_m : float
        RMS of the estimate's error over the time it has an estimate [m]
        (against the moving truth on a time-varying field).
    crossings : int
        Crossings of the true max-gradient depth by the vehicle.
    energy_J : float
        Thruster energy ∫P dt [J].
    energy_per_crossing_J : float or None
        ``energy_J / crossings`` [J] (None without crossings).
    steady_state_error_m : float
        Mean absolute error of the estimate over the last 200 s (or fifth of the run) [m].
    estimate_final : float
        The estimate at the end [m].
    duration_s : float
        Simulated time [s].
    t_first_lock_s : float or None
        Time of the first lock [s]: the start of the first stretch of
        :data:`LOCK_TIME` (30 s) during which the estimate stayed within 1 m of
        the true max-gradient depth (None: never).
    """

    tracker: str
    t_converge_s: float | None
    fraction_within_1m: float | None
    rms_error_m: float
    crossings: int
    energy_J: float  # noqa: N815 - the JSON key
    energy_per_crossing_J: float | None  # noqa: N815 - the JSON key
    steady_state_error_m: float
    estimate_final: float
    duration_s: float
    t_first_lock_s: float | None = None

    def row(self) -> dict[str, Any]:
        """The comparison row: exactly the keys :data:`ROW_KEYS`."""
        d = asdict(self)
        return {k: d[k] for k in ROW_KEYS}


@dataclass(frozen=True)
class TrackResult:
    """Result of :func:`track`.

    Attributes
    ----------
    series : xarray.Dataset
        Along ``time`` [s]: ``z``, ``zref``, ``estimate``, ``z_true`` [m],
        ``y``, ``max_gradient_true`` [°C/m], ``F`` [N], ``P`` [W].
    metrics : TrackMetrics
        Summary.
    field : Field or None
        The environment the tracker ran in.
    """

    series: xr.Dataset
    metrics: TrackMetrics
    field: Field | None = None


def track(
    source: Any,
    tracker: Tracker,
    config: ESCConfig | None = None,
    *,
    duration: float = 2500.0,
    start_depth: float | None = None,
    leg: str = "down",
    time_varying: bool = False,
    rng: SeedLike = None,
    record_dt: float = 0.1,
    sample_dt: float = SAMPLE_DT,
    time_scale: float | None = None,
) -> TrackResult:
    """Run ``tracker`` in closed loop with the ESC replay's vehicle, sensors and field.

    Parameters
    ----------
    source : str, AnalyticProfile, Field, callable or xarray.Dataset
        The environment, as for :func:`ctdkit.esc.replay`.
    tracker : Tracker
        The depth-reference generator (reset at the start).
    config : ESCConfig, optional
        Vehicle (``k_pid``), sensors (``dist``, ``noise``), limits, step ``dt``
        and thrusters; default thesis table 6.3.
    duration : float, default 2500
        Simulated time [s].
    start_depth : float, optional
        Start depth of the vehicle [m]; default ``config.z_top``.
    leg, time_varying
        How to read a Dataset ``source`` (see :func:`ctdkit.esc.field_from_dataset`).
    rng : int or numpy.random.Generator, optional
        Seed of the sensor noise.
    record_dt : float, default 0.1
        Interval of the stored series [s].
    sample_dt : float, default 0.1
        Interval between two calls of the tracker's :meth:`~Tracker.step` [s]
        (the sensor rate; at least ``config.dt``).  Between calls the compiled
        plant (:class:`ctdkit.esc.Plant`) runs at ``config.dt`` with the
        reference ramped linearly to the tracker's new reference.  The thesis
        ESC (:class:`ThesisESC`) runs its compiled update at every step
        ``config.dt`` instead, exactly as :func:`ctdkit.esc.replay`.  The
        other built-in trackers run compiled (same numbers); at the end their
        ``estimate`` and ``mode`` are the run's, but not the rest of their
        state: call :meth:`~Tracker.reset` before stepping them by hand.
    time_scale : float, optional
        Replay a recorded T(z, t) this many times faster
        (:func:`ctdkit.esc.replay.scaled_field`; default: at most one day of
        replay).  A recorded field is judged against the maximum within the
        limits ``[z_top, z_bottom]``.

    Returns
    -------
    TrackResult

    Examples
    --------
    >>> from ctdkit.trackers import NewtonESC
    >>> cfg = ESCConfig(dt=0.01)
    >>> r = track("gaussian", NewtonESC(), cfg, duration=200, start_depth=10.0)
    >>> r.metrics.t_converge_s < 90, abs(r.metrics.estimate_final - 15.0) < 0.05
    (True, True)
    """
    config = ESCConfig() if config is None else config
    if not duration > 0:
        raise ValueError(f"duration must be > 0 [s]; found {duration!r}")
    if start_depth is not None and not math.isfinite(float(start_depth)):
        raise ValueError(f"start_depth must be a finite depth [m]; found {start_depth!r}")
    if not (math.isfinite(sample_dt) and sample_dt > 0):
        raise ValueError(f"sample_dt must be > 0 [s]; found {sample_dt!r}")
    field = make_field(source, config, duration=duration, leg=leg, time_varying=time_varying)
    field = reachable_truth(scaled_field(field, time_scale)[0], config)
    dt = config.dt
    n = int(round(duration / dt))
    stride = max(1, int(round(record_dt / dt)))
    z0 = config.z_top if start_depth is None else float(start_depth)
    z0 = float(np.clip(z0, config.z_top, config.z_bottom))
    tracker.reset(0.0, z0)
    if isinstance(tracker, ThesisESC):  # the compiled ESC update, as in replay(mission="esc")
        esc = tracker.config
        run_cfg = esc.replace(
            **{
                k: getattr(config, k)
                for k in ("k_pid", "dist", "noise", "thrusters", "n_sensors", "dt")
            }
        )
        plant = Plant(field, run_cfg, n, z0, rng=rng, stride=stride)
        plant.run(n, None, ESC_CODE)
        out = plant.out[:, : plant.row]
        est = out[4].copy()
        tracker.controller = plant.ctrl
        tracker.estimate = plant.ctrl.z_hat_maf
    else:
        plant = Plant(field, config, n, z0, rng=rng, stride=stride)
        h = max(1, int(round(sample_dt / dt)))
        n_samples = -(-n // h)
        noise = plant.noise(n_samples)
        packed = pack(tracker)
        if packed is None:
            t_s, est_s = _run_python(plant, tracker, noise, n_samples, h, config)
        else:
            t_s, est_s = _run_compiled(plant, tracker, packed, noise, n_samples, h, z0, config)
        out = plant.out[:, : plant.row]
        est = est_s[np.searchsorted(t_s, out[0] + 1e-9 * dt, side="right") - 1]
    time = out[0].copy()
    z_true, g_true = field.truth(time)
    metrics = _metrics(
        tracker.name,
        time,
        out[1],
        est,
        out[5],
        z_true,
        g_true,
        plant.crossings,
        plant.energy,
        config,
        duration,
    )
    series = xr.Dataset(
        {
            "z": (
                "time",
                out[1].copy(),
                {"units": "m", "long_name": "Depth of the centre of mass"},
            ),
            "zref": ("time", out[2].copy(), {"units": "m", "long_name": "Depth reference"}),
            "estimate": (
                "time",
                est,
                {"units": "m", "long_name": "Tracker's estimate of the max-gradient depth"},
            ),
            "y": (
                "time",
                out[5].copy(),
                {"units": "degree_Celsius m-1", "long_name": "Measured gradient"},
            ),
            "F": ("time", out[6].copy(), {"units": "N", "long_name": "Thrust force (down +)"}),
            "P": ("time", out[7].copy(), {"units": "W", "long_name": "Thruster power"}),
            "z_true": ("time", z_true, {"units": "m", "long_name": "True max-gradient depth"}),
            "max_gradient_true": (
                "time",
                g_true,
                {"units": "degree_Celsius m-1", "long_name": "True maximum gradient"},
            ),
        },
        coords={"time": ("time", time, {"units": "s"})},
        attrs={
            "title": f"ctdkit tracker '{tracker.name}'",
            "tracker": tracker.name,
            "field": field.name,
        },
    )
    return TrackResult(series, metrics, field)


def _run_python(
    plant: Plant, tracker: Tracker, noise: np.ndarray, n_samples: int, h: int, config: ESCConfig
) -> tuple[np.ndarray, np.ndarray]:
    """The tracker's Python :meth:`~Tracker.step` every ``h`` steps over the compiled plant.

    The loop of every user-defined tracker, and the reference of the compiled
    loop of the built-in ones (:func:`_run_compiled`).  Returns the time and
    estimate of each sample.
    """
    dt = config.dt
    t_s, est_s = np.empty(n_samples), np.empty(n_samples)
    top, bottom = config.z_top, config.z_bottom
    acc, vs, step, follow = plant.acc, plant.vs, tracker.step, plant.follow
    for i in range(n_samples):
        t = i * h * dt
        r = step(t, float(vs[0]), float(acc[Y_NEXT] + noise[i]))
        t_s[i], est_s[i] = t, tracker.estimate
        follow(min(max(r, top), bottom), h)
    return t_s, est_s


def _run_compiled(
    plant: Plant,
    tracker: Tracker,
    p: np.ndarray,
    noise: np.ndarray,
    n_samples: int,
    h: int,
    z0: float,
    config: ESCConfig,
) -> tuple[np.ndarray, np.ndarray]:
    """The loop of :func:`_run_python` for a built-in tracker, compiled (:func:`run_tracker`).

    The sensor noise of every step is drawn at once (the same numbers as the
    per-sample draws of :meth:`Plant.run`); at the end the tracker's
    ``estimate`` and ``mode`` are those of the compiled state.
    """
    s, bins = new_state(p, tracker)
    n = plant.remaining
    t_s, est_s = np.empty(n_samples), np.empty(n_samples)
    rows = run_tracker(
        p,
        s,
        bins,
        z0,
        n,
        h,
        config.dt,
        config.z_top,
        config.z_bottom,
        np.ascontiguousarray(noise, dtype=np.float64),
        *plant.state_arrays(),
        plant.sensor_noise(n),
        plant.stride,
        plant.out,
        plant.acc,
        plant.sensors,
        t_s,
        est_s,
    )
    if rows < 0:  # pragma: no cover - the bin table spans the limits and their range again
        raise RuntimeError(f"tracker {tracker.name!r}: the vehicle left the depth-bin table")
    plant.advanced(n, rows)
    unpack(tracker, p, s)
    return t_s, est_s


def _metrics(
    name: str,
    time: np.ndarray,
    z: np.ndarray,
    est: np.ndarray,
    y: np.ndarray,
    z_true: np.ndarray,
    g_true: np.ndarray,
    crossings: int,
    energy: float,
    config: ESCConfig,
    duration: float,
) -> TrackMetrics:
    have = np.isfinite(est)
    filled = np.where(have, est, np.inf)  # no estimate yet counts as not converged
    base = compute_metrics(
        time,
        filled,
        filled,
        y,
        z_true,
        g_true,
        have,
        period=config.period,
        crossings=crossings,
        energy=energy,
        duration=duration,
    )
    if have.any():
        err = est[have] - z_true[have]
        rms = float(np.sqrt(np.mean(err**2)))
    else:
        rms = math.nan
    lock = first_lock(time, est, z_true)
    within = fraction_within(time, z, z_true, lock)
    return TrackMetrics(
        tracker=name,
        t_converge_s=base.t_converge_s,
        fraction_within_1m=within,
        rms_error_m=rms,
        crossings=int(crossings),
        energy_J=float(energy),
        energy_per_crossing_J=energy / crossings if crossings else None,
        steady_state_error_m=base.steady_state_error_m,
        estimate_final=float(est[-1]),
        duration_s=float(duration),
        t_first_lock_s=lock,
    )
