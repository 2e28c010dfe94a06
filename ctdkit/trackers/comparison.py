r"""Run several trackers on the same field and tabulate the comparison metrics.

:func:`compare_trackers` (formerly :func:`compare`, still an alias) runs each
named tracker (:data:`TRACKERS`) through :func:`ctdkit.trackers.track` on one
field, from the same start depth, with
the same vehicle, sensors and energy model; :func:`compare_suite` does it for
every built-in profile (the time-varying field included) and any extra
sources, and :func:`suite_table` / :func:`to_markdown` turn the rows into a
table for the docs.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ctdkit._typing import SeedLike
from ctdkit._validation import check_choice
from ctdkit.esc import ESCConfig, make_field
from ctdkit.esc.metrics import fraction_within
from ctdkit.esc.recorded import TruthFlags
from ctdkit.esc.replay import reachable_truth, scaled_field
from ctdkit.trackers.base import TRACKERS, Tracker
from ctdkit.trackers.newton import NewtonESC, ProfiledNewtonESC
from ctdkit.trackers.simulate import ROW_KEYS, SAMPLE_DT, ThesisESC, TrackResult, track
from ctdkit.trackers.yoyo import (
    AverageGradientBandTracker,
    GradientThresholdTracker,
    PeakGradientTracker,
)

__all__ = [
    "TRACKERS",
    "Comparison",
    "compare",
    "compare_suite",
    "compare_trackers",
    "default_start",
    "make_tracker",
    "suite_table",
    "to_markdown",
    "truth_columns",
]

#: How far above the true max-gradient depth the comparison starts by default [m].
START_OFFSET = 5.0


def make_tracker(name: str, config: ESCConfig | None = None, **options: Any) -> Tracker:
    """Build the tracker ``name`` (one of :data:`TRACKERS`) for the limits of ``config``.

    The thesis ESC takes every parameter from ``config``; the other trackers
    take only the limits from it (and their own defaults otherwise).
    ``options`` are passed to the tracker's constructor.

    Examples
    --------
    >>> make_tracker("peak", ESCConfig(z_bottom=20.0)).z_bottom
    20.0
    """
    check_choice(name, "tracker", TRACKERS)
    config = ESCConfig() if config is None else config
    limits = {"z_top": config.z_top, "z_bottom": config.z_bottom}
    if name == "esc":
        return ThesisESC(config.replace(**options) if options else config)
    if name == "esc-newton":
        return NewtonESC(**{**limits, **options})
    if name == "esc-scan":
        return ProfiledNewtonESC(**{"speed": 0.5, "search_range": 6.0, **limits, **options})
    if name == "esc-rescan":
        from ctdkit.trackers.rescan import RescanESC

        return RescanESC(**{**limits, **options})
    cls = {
        "esc-profile": ProfiledNewtonESC,
        "threshold": GradientThresholdTracker,
        "peak": PeakGradientTracker,
        "band": AverageGradientBandTracker,
    }[name]
    return cls(**{**limits, **options})


def default_start(source: Any, config: ESCConfig, **kwargs: Any) -> float:
    """The comparison's default start: 5 m above the true max-gradient depth at t = 0 [m].

    Examples
    --------
    >>> default_start("thesis-parabola", ESCConfig())
    10.0
    """
    field = make_field(source, config, **kwargs)
    z_true = float(field.truth(0.0)[0])
    return float(np.clip(z_true - START_OFFSET, config.z_top, config.z_bottom))


@dataclass(frozen=True)
class Comparison:
    """Result of :func:`compare`.

    Attributes
    ----------
    results : dict of str to TrackResult
        Each tracker's run, by name.
    start_depth : float
        The common start depth [m].
    """

    results: dict[str, TrackResult]
    start_depth: float

    def rows(self) -> list[dict[str, Any]]:
        """One row per tracker with the keys :data:`ROW_KEYS`."""
        return [r.metrics.row() for r in self.results.values()]


def compare_trackers(
    source: Any,
    trackers: Sequence[str] = TRACKERS,
    config: ESCConfig | None = None,
    *,
    duration: float | None = None,
    start_depth: float | None = None,
    leg: str = "down",
    time_varying: bool = False,
    rng: SeedLike = 0,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    time_scale: float | None = None,
    sample_dt: float = SAMPLE_DT,
) -> Comparison:
    """Run each tracker on ``source`` from the same start and collect the metrics.

    Parameters
    ----------
    source : str, AnalyticProfile, Field, callable or xarray.Dataset
        The environment (as for :func:`ctdkit.esc.replay`).
    trackers : sequence of str, default all of :data:`TRACKERS`
        Which trackers to run.
    config : ESCConfig, optional
        Vehicle, sensors, limits, step and the thesis ESC's parameters
        (default table 6.3).
    duration : float, optional
        Simulated time [s]; default 2500, and the (scaled) span of a recorded
        T(z, t) (at least 2500 s).
    start_depth : float, optional
        Start depth [m]; default 5 m above the true max-gradient depth
        (:func:`default_start`).
    leg, time_varying
        How to read a Dataset ``source``.
    time_scale : float, optional
        Replay a recorded T(z, t) this many times faster (default: at most
        one day of replay, :func:`ctdkit.esc.replay.scaled_field`).
    sample_dt : float, default 0.1
        Interval between two tracker updates [s] (:func:`track`).
    rng : int or Generator, default 0
        Seed of the sensor noise (the same for every tracker).
    options : mapping, optional
        Extra constructor options per tracker name.

    Returns
    -------
    Comparison

    Examples
    --------
    >>> c = compare_trackers("gaussian", ["esc", "esc-newton"], ESCConfig(dt=0.01), duration=300)
    >>> [row["tracker"] for row in c.rows()]
    ['esc', 'esc-newton']
    """
    config = ESCConfig() if config is None else config
    names = list(trackers)
    if not names:
        raise ValueError("trackers must name at least one tracker; found none")
    for name in names:
        check_choice(name, "tracker", TRACKERS)
    kw = {"duration": 2500.0 if duration is None else duration}
    field = make_field(source, config, leg=leg, time_varying=time_varying, **kw)
    field = reachable_truth(scaled_field(field, time_scale)[0], config)
    if duration is None:
        duration = 2500.0
        if field.recorded and field.time_varying:
            duration = max(duration, float(field.times[-1]))
    z0 = default_start(field, config) if start_depth is None else float(start_depth)
    options = options or {}
    results = {}
    for name in names:
        trk = make_tracker(name, config, **dict(options.get(name, {})))
        results[name] = track(
            field, trk, config, duration=duration, start_depth=z0, rng=rng, sample_dt=sample_dt
        )
    return Comparison(results, z0)


#: Keys :func:`truth_columns` adds to a comparison row on a recorded field, in order.
TRUTH_KEYS = ("ambiguous_share", "no_thermocline_share", "fraction_within_1m_clear")


def truth_columns(result: TrackResult, flags: TruthFlags) -> dict[str, float | None]:
    """How well-defined the truth was, and the fraction within 1 m over the time it was.

    ``ambiguous_share`` and ``no_thermocline_share`` are the shares of the
    replay's time whose truth is ambiguous or has no thermocline
    (:func:`ctdkit.esc.recorded.truth_flags`); ``fraction_within_1m_clear``
    is ``fraction_within_1m`` (the vehicle within 1 m of the moving truth after
    the first lock) counted only over the time with neither: reported *beside*
    the raw fraction, never instead of it.

    Examples
    --------
    >>> from ctdkit.esc import field_from_profiles
    >>> from ctdkit.esc.recorded import truth_flags
    >>> from ctdkit.trackers import NewtonESC, track
    >>> z = np.arange(0.0, 30.0, 0.5)
    >>> step = [20 - 2 * np.tanh((z - c) / 1.5) for c in (12.0, 14.0)]
    >>> f = field_from_profiles([0, 600], z, step)
    >>> cfg = ESCConfig(dt=0.01)
    >>> r = track(f, NewtonESC(), cfg, duration=600, start_depth=10.0)
    >>> cols = truth_columns(r, truth_flags(f, cfg))
    >>> cols["ambiguous_share"], cols["no_thermocline_share"]
    (0.0, 0.0)
    >>> cols["fraction_within_1m_clear"] == r.metrics.fraction_within_1m
    True
    """
    s = result.series
    t = s["time"].values
    ambiguous, flat = flags.at(t)
    within = fraction_within(
        t, s["z"].values, s["z_true"].values, result.metrics.t_first_lock_s,
        where=~(ambiguous | flat),
    )  # fmt: skip
    return {
        "ambiguous_share": float(np.mean(ambiguous)),
        "no_thermocline_share": float(np.mean(flat)),
        "fraction_within_1m_clear": within,
    }


#: The former name of :func:`compare_trackers` (kept working).
compare = compare_trackers


def compare_suite(
    extra: Mapping[str, Any] | None = None,
    trackers: Sequence[str] = TRACKERS,
    config: ESCConfig | None = None,
    *,
    builtins: Iterable[str] | None = None,
    duration: float = 2500.0,
    start_offsets: Sequence[float] = (-START_OFFSET, START_OFFSET),
    rng: SeedLike = 0,
    progress: bool = False,
) -> pd.DataFrame:
    """Compare the trackers on every built-in profile (and ``extra`` sources).

    Parameters
    ----------
    extra : mapping of str to source, optional
        More fields by name (e.g. casts read from files).
    trackers, config, duration, rng
        As in :func:`compare`.
    builtins : iterable of str, optional
        Built-in profiles to include; default all of ``ctdkit.datasets.names()``.
    start_offsets : sequence of float, default (−5, 5)
        Start depths relative to the true max-gradient depth at t = 0 [m]
        (negative: above); each gives its own rows.
    progress : bool, default False
        Show a progress bar (tqdm).

    Returns
    -------
    pandas.DataFrame
        One row per (profile, tracker): ``profile``, ``start_depth`` and the
        keys of :data:`ROW_KEYS`.

    Examples
    --------
    >>> df = compare_suite(builtins=["gaussian"], trackers=["esc-newton"],
    ...                    config=ESCConfig(dt=0.01), duration=100)
    >>> list(df.columns[:3]), df["start_depth"].tolist()
    (['profile', 'start_depth', 'tracker'], [10.0, 20.0])
    """
    from ctdkit import datasets

    names = datasets.names() if builtins is None else list(builtins)
    sources: dict[str, Any] = {n: n for n in names}
    sources.update(extra or {})
    items = list(sources.items())
    if progress:
        from tqdm.auto import tqdm

        items = tqdm(items, desc="fields", unit="field")
    config = ESCConfig() if config is None else config
    rows = []
    for name, src in items:
        field = make_field(src, config, duration=duration)
        z_true = float(field.truth(0.0)[0])
        for offset in start_offsets:
            z0 = float(np.clip(z_true + offset, config.z_top, config.z_bottom))
            c = compare(field, trackers, config, duration=duration, start_depth=z0, rng=rng)
            rows += [{"profile": name, "start_depth": z0, **r} for r in c.rows()]
    return suite_table(rows)


def suite_table(rows: Iterable[Mapping[str, Any]]) -> pd.DataFrame:
    """Rows (dicts with :data:`ROW_KEYS`, optionally ``profile``) as a DataFrame.

    Examples
    --------
    >>> suite_table([{"tracker": "esc", "crossings": 3}]).columns[:2].tolist()
    ['tracker', 't_converge_s']
    """
    df = pd.DataFrame(list(rows))
    lead = [c for c in ("profile", "start_depth") if c in df.columns]
    for key in ROW_KEYS:
        if key not in df.columns:
            df[key] = None
    return df[lead + list(ROW_KEYS)]


def to_markdown(df: pd.DataFrame, digits: int = 3) -> str:
    """A GitHub-flavoured markdown table of ``df`` (floats to ``digits`` significant digits).

    Examples
    --------
    >>> print(to_markdown(pd.DataFrame({"tracker": ["esc"], "energy_J": [3811.06]})))
    | tracker | energy_J |
    |---|---|
    | esc | 3811 |
    """

    def fmt(v: Any) -> str:
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return "—"
        if isinstance(v, (float, np.floating)):
            return f"{v:.0f}" if abs(v) >= 10**digits else f"{v:.{digits}g}"
        return str(v)

    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(fmt(v) for v in row) + " |")
    return "\n".join(lines)
