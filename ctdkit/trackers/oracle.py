r"""A benchmark bound, not a field method: a tracker that is told the true max-gradient depth.

No tracker can do better than the vehicle allows.  :class:`OracleTracker`
knows the true max-gradient depth z*(t) of the field at every moment (the
truth the comparison metrics use, :meth:`ctdkit.esc.Field.truth`, taken
within the mission limits on a recorded field) — *causally*: at time t it
knows z*(t), not the future — and moves the same plant towards it as fast as
the profiler's traverses move: the reference ramps towards z*(t) at ``speed``
(default 0.5 m/s, the speed of ``esc-scan``'s and ``esc-rescan``'s traverses,
the fastest any built-in tracker commands) and the PD-controlled vehicle
follows it with its own lag (:class:`ctdkit.esc.Plant`).  No dither, no
search, no detection delay.  Its fraction of time within 1 m after its first
lock is an **upper bound** for every tracker on that field: where it is below
a goal, no tracker reaches the goal (the truth jumps further or faster than
the vehicle can follow).

``delay`` gives a second, information-limited bound: the oracle learns z*
only ``delay`` seconds late (z*(t − delay)), the time a tracker needs at
least to notice a change by measuring it (e.g. a re-scan of ±15 m at
0.5 m/s, 60 s).

:func:`ctdkit.trackers.track` runs it compiled
(``ctdkit.trackers.kernels.oracle_step``, the truth table in the tracker's
bin table); :meth:`OracleTracker.step` is the reference the tests hold it to.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ctdkit._typing import FloatArray
from ctdkit._validation import check_positive
from ctdkit.trackers.base import Ramp, Tracker, check_limits

__all__ = ["OracleTracker"]


class OracleTracker(Tracker):
    r"""Move the vehicle to the true max-gradient depth as fast as the profiler moves (a bound).

    Parameters
    ----------
    field : ctdkit.esc.Field
        The field the tracker runs in, *as* :func:`~ctdkit.trackers.track`
        runs it (:func:`~ctdkit.trackers.compare_trackers` and the benchmarks
        pass their scaled field): its truth ``z_true(times)`` is what the
        oracle is told.  On a recorded field the truth is taken within
        ``[z_top, z_bottom]`` (:meth:`~ctdkit.esc.Field.truth_within`), as
        ``track`` does.
    speed : float, default 0.5
        Speed of the depth reference [m/s].
    delay : float, default 0
        The oracle knows z*(t − ``delay``) at time t [s] (z*(0) before
        ``delay``): 0 is the kinematic bound, > 0 an information-limited one.
    z_top, z_bottom : float, default 0.675, 30
        Limits [m].

    Notes
    -----
    At each sample t the reference moves towards clip(z*(t − δ), z_top,
    z_bottom) by at most ``speed``·Δt (:class:`~ctdkit.trackers.base.Ramp`);
    z* is the field's truth interpolated linearly in time, as the metrics
    take it.  :attr:`estimate` is z*(t − δ): the oracle's first lock is at the
    start (δ = 0), and its fraction within 1 m counts the transit from the
    start depth.  Not in :data:`~ctdkit.trackers.TRACKERS` (it needs the
    field): a column beside them in the benchmark tables.

    Examples
    --------
    >>> from ctdkit.esc import ESCConfig, field_from_profiles
    >>> from ctdkit.trackers import track
    >>> z = np.arange(0.0, 30.0, 0.5)
    >>> f = field_from_profiles([0, 600], z, [20 - 2 * np.tanh((z - c) / 1.5) for c in (10, 20)])
    >>> r = track(f, OracleTracker(f), ESCConfig(dt=0.01), duration=600, start_depth=5.0)
    >>> r.metrics.t_first_lock_s, round(r.metrics.fraction_within_1m, 2)
    (0.0, 0.99)
    """

    name = "oracle"

    def __init__(
        self,
        field: Any,
        *,
        speed: float = 0.5,
        delay: float = 0.0,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
    ) -> None:
        self.z_top, self.z_bottom = check_limits(z_top, z_bottom)
        self.delay = check_positive(delay, "delay", allow_zero=True)
        self.ramp = Ramp(speed, self.z_top, self.z_bottom)
        times = getattr(field, "times", None)
        if times is None or not hasattr(field, "z_true"):
            raise TypeError(
                f"OracleTracker needs a ctdkit.esc.Field (times, z_true); found {type(field)!r}"
            )
        if getattr(field, "recorded", False):
            from ctdkit.esc.recorded import MAX_SPAN  # not at import: ctdkit.esc loads numba

            span = float(times[-1] - times[0])
            if span > MAX_SPAN * (1 + 1e-9):
                raise ValueError(
                    f"OracleTracker: the recorded field spans {span:.0f} s, more than one day "
                    f"({MAX_SPAN:.0f} s), and track() replays it faster; pass the field as it "
                    "runs: ctdkit.esc.replay.scaled_field(field)[0]"
                )
            field = field.truth_within(self.z_top, self.z_bottom)
        #: Times [s] and true max-gradient depths [m] the oracle is told.
        self.times: FloatArray = np.ascontiguousarray(field.times, dtype=np.float64)
        self.z_true: FloatArray = np.ascontiguousarray(field.z_true, dtype=np.float64)
        if self.delay > 0:
            self.name = f"oracle+{self.delay:g}s"

    def truth(self, t: float) -> float:
        """z*(t − delay) [m]: the depth the oracle is told at time ``t`` [s]."""
        return float(np.interp(max(t - self.delay, 0.0), self.times, self.z_true))

    def reset(self, t: float, z: float) -> None:  # noqa: D102
        self.ramp.reset(t, z)
        self.estimate = math.nan
        self.mode = "oracle"

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        self.estimate = self.truth(t)
        self.ramp.go(self.estimate)
        return self.ramp.advance(t)
