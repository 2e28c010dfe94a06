r"""Look again when the held peak fades: a re-scan policy around :class:`ProfiledNewtonESC`.

On a moving thermocline the maximum an ESC holds can stop being the largest
one (a lake's diurnal warm layer, the fine structure of a glider section).
A local seeker never notices: it stays on the peak it holds.
:class:`RescanESC` watches the gradient it measures while Newton ESC holds a
peak and starts a new traverse (:class:`ProfiledNewtonESC`'s search phase)
when that gradient has *faded*: its running mean (time constant ``memory``)
fell below ``fraction`` of the best running mean since the last hand-over.
An optional timer (``every``) re-scans anyway, for a peak that keeps its
strength while another one grows; with ``backoff`` > 1 the timer waits longer
after each re-scan that finds the peak it left, so that a steady field pays
for ever fewer traverses.

The tracker's step logic is :class:`ProfiledNewtonESC`'s, unchanged: the
policy only decides when to start a new traverse from the depth where the
vehicle is (the first one ±6 m, as ``esc-scan``; the later ones ±15 m by
default, since the new maximum can be farther).  :func:`ctdkit.trackers.track`
runs it compiled (``ctdkit.trackers.kernels.rescan_step``: the compiled
``ProfiledNewtonESC`` step inside the same watch); :meth:`RescanESC.step` is
the reference the tests hold it to.
"""

from __future__ import annotations

import math
from typing import Any

from ctdkit._validation import check_positive
from ctdkit.trackers.base import Tracker
from ctdkit.trackers.newton import ProfiledNewtonESC

__all__ = ["RescanESC"]


class RescanESC(Tracker):
    r"""Improved ESC that re-scans when the gradient it holds fades (or on a timer).

    Parameters
    ----------
    fraction : float, default 0.7
        Re-scan when the running mean of the measured gradient falls below
        this fraction of its best value since the last hand-over to Newton ESC.
    memory : float, default 30
        Time constant of the running mean [s] (one thesis perturbation period).
    settle : float, default 60
        Time after a hand-over before the best value counts [s] (the transit
        and Newton's warm-up measure off the peak).
    every : float, optional
        Also re-scan this long after each hand-over [s]; default only on a fade.
    backoff : float, default 1
        After a re-scan that hands over within 1 m of the estimate it left
        (the same peak), the timer's interval grows by this factor; a re-scan
        that moves the estimate farther resets it to ``every``.  1: a fixed
        timer; another value needs ``every``.  A steady peak is then re-scanned
        ever less often (``every``, then 2×, 4×, … with 2) while a field that
        keeps moving is re-scanned every ``every`` seconds.
    search_range : float or None, default 6
        Half-height of the *first* traverse about the start depth [m] (the
        ``esc-scan`` start); None: the full range between the limits.
    rescan_range : float or None, default 15
        Half-height of the later traverses about the vehicle [m] (a lake's
        whole column; the 14–34 m jumps of a glider section); None: the full
        range (on a 300 m glider dive a full traverse costs ≈ 20 min).
    speed : float, default 0.5
        Vertical speed of the traverses and transits [m/s].
    z_top, z_bottom : float, default 0.675, 30
        Limits [m].
    **newton : Any
        Further options of :class:`ProfiledNewtonESC` (``bin_size``, ...) and
        of its :class:`NewtonESC` (``omega``, ``a2``, ...).

    Notes
    -----
    With ŷ the running mean, ŷ(t + Δt) = ŷ + (y − ŷ)·Δt/τ, τ = ``memory``, and
    ŷ_best = max ŷ over the time since hand-over + ``settle``, a traverse
    restarts when ŷ < ``fraction``·ŷ_best (and ŷ_best > 0), or when the timer's
    interval has passed since the hand-over: ``every`` at first, multiplied by
    ``backoff`` after each re-scan that hands over within 1 m of the estimate it
    left, ``every`` again after one that moved farther.  :attr:`estimate`
    keeps the last estimate during a traverse (the vehicle still knows where the
    peak was); :attr:`rescans` counts the traverses after the first.

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(g=1.0, sigma=2.0)
    >>> trk = RescanESC(z_bottom=30.0)
    >>> trk.reset(0.0, 10.0)
    >>> z = 10.0
    >>> for k in range(1, 1201):      # 120 s at 10 Hz, a vehicle that follows exactly
    ...     z = trk.step(k * 0.1, z, float(prof.gradient(z)))
    >>> trk.mode, abs(trk.estimate - 15.0) < 0.3, trk.rescans
    ('newton', True, 0)
    """

    name = "esc-rescan"

    def __init__(
        self,
        *,
        fraction: float = 0.7,
        memory: float = 30.0,
        settle: float = 60.0,
        every: float | None = None,
        backoff: float = 1.0,
        search_range: float | None = 6.0,
        rescan_range: float | None = 15.0,
        speed: float = 0.5,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
        **newton: Any,
    ) -> None:
        self.fraction = check_positive(fraction, "fraction")
        if not self.fraction < 1.0:
            raise ValueError(f"fraction must be in (0, 1); found {fraction!r}")
        self.memory = check_positive(memory, "memory")
        self.settle = check_positive(settle, "settle", allow_zero=True)
        self.every = None if every is None else check_positive(every, "every")
        self.backoff = check_positive(backoff, "backoff")
        if self.backoff < 1.0:
            raise ValueError(f"backoff must be >= 1; found {backoff!r}")
        if self.backoff != 1.0 and self.every is None:
            raise ValueError(
                f"backoff={backoff!r} needs a timer to back off: give every (the re-scan "
                "interval [s]) too"
            )
        common = {"speed": speed, "z_top": z_top, "z_bottom": z_bottom, **newton}
        self.first = ProfiledNewtonESC(search_range=search_range, **common)
        self.again = ProfiledNewtonESC(search_range=rescan_range, **common)
        self.inner = self.first
        self.z_top, self.z_bottom = self.first.z_top, self.first.z_bottom

    def reset(self, t: float, z: float) -> None:  # noqa: D102
        self.inner = self.first
        self.inner.reset(t, z)
        self.estimate = math.nan
        self.mode = self.inner.mode
        self.rescans = 0
        self._interval = math.inf if self.every is None else self.every
        self._before = math.nan
        self._watch(t)

    def _watch(self, t: float) -> None:
        """Forget the gradient history (a traverse starts or Newton ESC takes over at ``t``)."""
        self._t_hand = math.inf
        self._t_last = t
        self._mean = math.nan
        self._best = 0.0

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        ref = self.inner.step(t, z, y)
        if math.isfinite(self.inner.estimate):
            self.estimate = self.inner.estimate
        self.mode = self.inner.mode
        if self.mode != "newton":
            return ref
        if not math.isfinite(self._t_hand):  # hand-over at this step
            self._t_hand = t
            if math.isfinite(self._before) and self.every is not None:
                # the re-scan found the peak it left: look less often; a new one: as often again
                moved = abs(self.estimate - self._before) > 1.0
                self._interval = self.every if moved else self._interval * self.backoff
        dt, self._t_last = t - self._t_last, t
        if not math.isfinite(self._mean):
            self._mean = y
        else:
            self._mean += (y - self._mean) * min(1.0, dt / self.memory)
        if t - self._t_hand >= self.settle:
            self._best = max(self._best, self._mean)
        faded = self._best > 0 and self._mean < self.fraction * self._best
        due = t - self._t_hand >= self._interval
        if faded or due:
            self._before = self.estimate
            self.inner = self.again
            self.inner.reset(t, z)  # a new traverse from where the vehicle is
            self.mode = self.inner.mode
            self.rescans += 1
            self._watch(t)
        return ref
