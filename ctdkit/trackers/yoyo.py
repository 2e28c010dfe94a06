r"""Classic yo-yo thermocline trackers reviewed in thesis §2.4 (pure numpy).

Three published strategies, each a small state machine with the
:class:`~ctdkit.trackers.base.Tracker` interface.  All three move the depth
reference at a constant vertical ``speed`` between turning depths (so the PD
controller never sees a step), bin-average the two-sensor gradient in depth
bins of ``bin_size`` along each leg, and never command a depth outside
``[z_top, z_bottom]`` (the mission's safety depths, *Zmin*/*Zmax*).

The papers do not all publish their thresholds.  Here every gradient threshold
is a **fraction of a reference gradient** ``g_ref``: by default (``g_ref=None``)
the tracker starts with one full traverse between the mission limits and takes
``g_ref`` = the peak binned gradient of that first profile; pass ``g_ref=1.0``
to give the thresholds in °C/m instead.

=====================================  ==============================================
tracker                                source
=====================================  ==============================================
:class:`GradientThresholdTracker`      Cruz & Matos (MARES AUV), thesis refs. [12, 13]
:class:`PeakGradientTracker`           Zhang et al. (Tethys AUV), thesis refs. [38, 39]
:class:`AverageGradientBandTracker`    Petillo et al. (MOOS-IvP), thesis ref. [25]
=====================================  ==============================================

References
----------
.. [1] N. A. Cruz and A. C. Matos, "Reactive AUV motion for thermocline
   tracking", OCEANS'10 IEEE Sydney, 2010 (MARES AUV; thesis ref. [12]).
.. [2] Y. Zhang, J. G. Bellingham, M. A. Godin, J. P. Ryan, "Using an autonomous
   underwater vehicle to track the thermocline based on peak-gradient
   detection", IEEE J. Oceanic Eng. 37(3), 544–553, 2012 (Tethys AUV).
.. [3] S. Petillo, A. Balasuriya, H. Schmidt, "Autonomous adaptive environmental
   assessment and feature tracking via autonomous underwater vehicles",
   OCEANS'10 IEEE Sydney, 2010, doi:10.1109/OCEANSSYD.2010.5603513 (MOOS-IvP).
"""

from __future__ import annotations

import math

from ctdkit._validation import check_positive
from ctdkit.trackers.base import BinnedLeg, FullProfile, LegBins, Ramp, Tracker, check_limits

__all__ = ["AverageGradientBandTracker", "GradientThresholdTracker", "PeakGradientTracker"]


class _YoYoTracker(Tracker):
    """Shared skeleton: optional first full profile, then a leg-by-leg yo-yo."""

    def __init__(
        self,
        *,
        g_ref: float | None,
        speed: float,
        bin_size: float,
        z_top: float,
        z_bottom: float,
        tolerance: float,
    ) -> None:
        self.z_top, self.z_bottom = check_limits(z_top, z_bottom)
        self.g_ref = None if g_ref is None else check_positive(g_ref, "g_ref")
        self.speed = check_positive(speed, "speed")
        self.bin_size = check_positive(bin_size, "bin_size")
        self.tolerance = check_positive(tolerance, "tolerance")
        self.ramp = Ramp(self.speed, self.z_top, self.z_bottom)
        self.bins = LegBins(self.bin_size)
        self.profile = FullProfile(self.ramp, self.bin_size, self.tolerance)

    # -- hooks --------------------------------------------------------------
    def _needs_profile(self) -> bool:
        return self.g_ref is None

    def _begin(self, t: float, z: float, first: BinnedLeg | None) -> None:
        """Start the yo-yo (after the first profile if there was one)."""
        raise NotImplementedError

    def _track(self, t: float, z: float, y: float) -> None:
        """Process one sample of the yo-yo (may call :meth:`_turn`)."""
        raise NotImplementedError

    def _reference(self) -> float:
        """The reference gradient g_ref [°C/m] (known once the first profile is done)."""
        assert self._g is not None, "g_ref is set by the first profile"
        return self._g

    # -- machinery ----------------------------------------------------------
    def reset(self, t: float, z: float) -> None:  # noqa: D102
        self.estimate = math.nan
        self.ramp.reset(t, z)
        self.bins.clear()
        self._g = self.g_ref
        self._start_profile(t, z) if self._needs_profile() else self._begin_from(t, z, None)

    def _start_profile(self, t: float, z: float) -> None:
        self.mode = "profile"
        self.t_profile = t
        self.profile.start(z)

    def _begin_from(self, t: float, z: float, first: BinnedLeg | None) -> None:
        self.mode = "track"
        self.bins.clear()
        self._begin(t, z, first)

    def _leg_done(self) -> BinnedLeg:
        """Close the current leg and return its binned gradient."""
        leg = self.bins.leg()
        self.bins.clear()
        return leg

    def _go(self, target: float, down: bool) -> None:
        """Start a leg towards ``target`` [m], descending if ``down``."""
        self.down = down
        self.ramp.go(target)

    def _leg_end(self, z: float) -> bool:
        """True when the current leg has reached its turning depth."""
        return self.ramp.arrived(z, self.tolerance)

    def _away_from(self, z: float) -> float:
        """The mission limit farther from ``z``."""
        near_top = abs(z - self.z_top) <= abs(self.z_bottom - z)
        return self.z_bottom if near_top else self.z_top

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        if self.mode == "profile":
            zref = self.profile.step(t, z, y)
            if self.profile.done:
                first = self.profile.result
                assert first is not None  # done
                peak_z, peak_g = first.peak()
                self.estimate = peak_z
                if self._g is None:
                    self._g = peak_g if peak_g > 0 else math.inf
                self._begin_from(t, z, first)
            return zref
        self._track(t, z, y)
        return self.ramp.advance(t)


class GradientThresholdTracker(_YoYoTracker):
    r"""Gradient-threshold yo-yo (Cruz & Matos, MARES AUV; thesis §2.4, refs. [12, 13]).

    On each leg the binned gradient is compared with three thresholds.  The
    thermocline is *detected* on the leg when a bin exceeds ``thr_tc``; after
    a detection, once the gradient falls below ``thr_bot`` (descending) or
    ``thr_top`` (ascending), the vehicle goes on for a further vertical span
    ``z_span`` (the safety distance against false detections) and then turns.
    A leg on which the thermocline is not detected runs on to the safety depth
    (``z_bottom`` = *Zmax* descending, ``z_top`` = *Zmin* ascending): when the
    thermocline is lost the tracker falls back to a full-depth yo-yo until it
    detects it again.

    Parameters
    ----------
    thr_tc : float, default 0.5
        Detection threshold, as a fraction of ``g_ref``.
    thr_bot : float, default 0.25
        Threshold below the thermocline (turn when descending), fraction of ``g_ref``.
    thr_top : float, default 0.25
        Threshold above the thermocline (turn when ascending), fraction of ``g_ref``.
    z_span : float, default 1.0
        Vertical span travelled past the threshold crossing before turning [m].
    g_ref : float or None, default None
        Reference gradient [°C/m] the thresholds are fractions of.  ``None``:
        the peak binned gradient of a first full profile between the limits;
        ``1.0``: thresholds in °C/m and no first profile.
    speed : float, default 0.2
        Vertical speed of the yo-yo [m/s].
    bin_size : float, default 0.5
        Depth-bin height for the gradient [m].
    z_top, z_bottom : float, default 0.675, 30
        Safety depths *Zmin*, *Zmax* [m] (the thesis's mission limits).
    tolerance : float, default 0.1
        The vehicle has reached a turning depth when within this distance [m].

    Notes
    -----
    :attr:`estimate` is the depth of the largest binned gradient on the last
    leg where the thermocline was detected (first: on the first profile).
    The thesis's criticism (§2.4): the thresholds need a previous study of the
    thermocline (or the first profile), and the yo-yo spans the whole layer
    above ``thr_bot``/``thr_top`` plus ``2·z_span``.

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(sigma=2.0)
    >>> trk = GradientThresholdTracker(g_ref=0.225, bin_size=0.5)
    >>> trk.reset(0.0, 15.0)
    >>> z, zs = 15.0, []
    >>> for k in range(1, 4001):  # a vehicle that follows the reference exactly
    ...     z = trk.step(k * 0.1, z, float(prof.gradient(z)))
    ...     zs.append(z)
    >>> round(min(zs[2000:]), 1), round(max(zs[2000:]), 1), round(trk.estimate, 2)
    (10.2, 19.8, 15.01)
    """

    name = "threshold"

    def __init__(
        self,
        *,
        thr_tc: float = 0.5,
        thr_bot: float = 0.25,
        thr_top: float = 0.25,
        z_span: float = 1.0,
        g_ref: float | None = None,
        speed: float = 0.2,
        bin_size: float = 0.5,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
        tolerance: float = 0.1,
    ) -> None:
        super().__init__(
            g_ref=g_ref,
            speed=speed,
            bin_size=bin_size,
            z_top=z_top,
            z_bottom=z_bottom,
            tolerance=tolerance,
        )
        self.thr_tc = check_positive(thr_tc, "thr_tc")
        self.thr_bot = check_positive(thr_bot, "thr_bot")
        self.thr_top = check_positive(thr_top, "thr_top")
        self.z_span = check_positive(z_span, "z_span", allow_zero=True)

    def _begin(self, t: float, z: float, first: BinnedLeg | None) -> None:
        self._detected = False
        self._exit: float | None = None
        far = self._away_from(z)
        self._go(far, far == self.z_bottom)

    def _turn(self) -> None:
        leg = self._leg_done()
        if self._detected:
            self.estimate = leg.peak()[0]
        self._go(self.z_top if self.down else self.z_bottom, not self.down)
        self._detected = False
        self._exit = None

    def _track(self, t: float, z: float, y: float) -> None:
        down = self.down
        done = self.bins.add(z, y)
        if done is not None:
            z_bin, g_bin = done
            thr_exit = (self.thr_bot if down else self.thr_top) * self._reference()
            if g_bin > self.thr_tc * self._reference():
                self._detected, self._exit = True, None
            elif self._detected and g_bin < thr_exit:
                if self._exit is None:
                    self._exit = z_bin
            elif self._detected:
                self._exit = None
        past_span = self._exit is not None and (
            (z - self._exit if down else self._exit - z) >= self.z_span
        )
        if past_span or self._leg_end(z):
            self._turn()


class PeakGradientTracker(_YoYoTracker):
    r"""Peak-gradient yo-yo (Zhang et al., Tethys AUV; thesis §2.4, refs. [38, 39]).

    On each leg the tracker finds the peak of the binned gradient.  When the
    peak exceeds ``g_min``, the thermocline is the contiguous layer around the
    peak where the gradient stays above ``fraction`` × peak; the next leg
    turns at that layer's bounds widened by ``extension`` (*depth extension*)
    above and below.  When no peak exceeds ``g_min`` the next leg runs to the
    mission limit (full-depth yo-yo) until the thermocline is found again.

    Parameters
    ----------
    fraction : float, default 0.5
        The layer's bounds are where the gradient drops below this fraction of
        the leg's peak (0.5: full width at half maximum).
    extension : float, default 1.0
        Depth extension added above and below the layer [m].  Too small and a
        local maximum can fool the tracker (thesis §2.4).
    g_min : float, default 0.25
        Minimum peak gradient for a detection, as a fraction of ``g_ref``.
    g_ref, speed, bin_size, z_top, z_bottom, tolerance
        As in :class:`GradientThresholdTracker`.

    Notes
    -----
    :attr:`estimate` is the depth of the last detected peak.  The yo-yo's
    vertical span follows the layer width (plus ``2·extension``), so a broad
    thermocline means a long yo-yo.  Each new leg is at least ``extension``
    long.

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(sigma=2.0)
    >>> trk = PeakGradientTracker()
    >>> trk.reset(0.0, 15.0)
    >>> z, zs = 15.0, []
    >>> for k in range(1, 6001):
    ...     z = trk.step(k * 0.1, z, float(prof.gradient(z)))
    ...     zs.append(z)
    >>> round(min(zs[4000:]), 1), round(max(zs[4000:]), 1), round(trk.estimate, 2)
    (11.5, 18.5, 15.01)
    """

    name = "peak"

    def __init__(
        self,
        *,
        fraction: float = 0.5,
        extension: float = 1.0,
        g_min: float = 0.25,
        g_ref: float | None = None,
        speed: float = 0.2,
        bin_size: float = 0.5,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
        tolerance: float = 0.1,
    ) -> None:
        super().__init__(
            g_ref=g_ref,
            speed=speed,
            bin_size=bin_size,
            z_top=z_top,
            z_bottom=z_bottom,
            tolerance=tolerance,
        )
        self.fraction = check_positive(fraction, "fraction")
        if self.fraction >= 1:
            raise ValueError(f"fraction must be in (0, 1); found {fraction!r}")
        self.extension = check_positive(extension, "extension", allow_zero=True)
        self.g_min = check_positive(g_min, "g_min", allow_zero=True)

    def _bounds(self, leg: BinnedLeg) -> tuple[float, float]:
        """Next turning depths from a leg's binned gradient."""
        peak_z, peak_g = leg.peak()
        if not peak_g >= self.g_min * self._reference():
            return self.z_top, self.z_bottom
        self.estimate = peak_z
        top, bottom = leg.layer(self.fraction * peak_g, self.bin_size / 2)
        return top - self.extension, bottom + self.extension

    def _next(self, z: float, down: bool) -> None:
        """Go to the next turning depth, at least ``extension`` from ``z``."""
        minimum = max(self.extension, self.bin_size)
        self._go(max(self._bottom, z + minimum) if down else min(self._top, z - minimum), down)

    def _begin(self, t: float, z: float, first: BinnedLeg | None) -> None:
        self._top, self._bottom = (
            (self.z_top, self.z_bottom) if first is None else self._bounds(first)
        )
        self._next(z, self._away_from(z) == self.z_bottom)

    def _track(self, t: float, z: float, y: float) -> None:
        self.bins.add(z, y)
        if self._leg_end(z):
            self._top, self._bottom = self._bounds(self._leg_done())
            self._next(z, not self.down)


class AverageGradientBandTracker(_YoYoTracker):
    r"""Average-gradient band yo-yo (Petillo et al., MOOS-IvP; thesis §2.4, ref. [25]).

    The mission starts with a preliminary deep profile between the limits.
    The thermocline is the contiguous layer around the profile's gradient peak
    where the binned gradient exceeds the **mean gradient of the profile**;
    the vehicle yo-yos between that layer's top and bottom.  A new full
    profile is run every ``reprofile_period`` seconds, and as soon as a leg
    sees no gradient above the profile mean (the band is lost).

    Parameters
    ----------
    reprofile_period : float, default 1200
        Time between full profiles [s] (checked at the end of each leg).
    min_band : float, default 2.0
        Minimum yo-yo span [m]: a thinner band is widened about its centre.
    speed, bin_size, z_top, z_bottom, tolerance
        As in :class:`GradientThresholdTracker`.

    Notes
    -----
    The only threshold is the profile mean, so this tracker needs no tuning;
    the thesis's criticism (§2.4): a deep profile biases the mean low, which
    widens the band and the yo-yo around the gradient peak.  :attr:`estimate`
    is the depth of the largest binned gradient on the last leg (first: on the
    profile).

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(sigma=2.0)
    >>> trk = AverageGradientBandTracker()
    >>> trk.reset(0.0, 15.0)
    >>> z, zs = 15.0, []
    >>> for k in range(1, 6001):
    ...     z = trk.step(k * 0.1, z, float(prof.gradient(z)))
    ...     zs.append(z)
    >>> round(min(zs[4000:]), 1), round(max(zs[4000:]), 1), round(trk.estimate, 2)
    (11.0, 19.0, 15.01)
    """

    name = "band"

    def __init__(
        self,
        *,
        reprofile_period: float = 1200.0,
        min_band: float = 2.0,
        speed: float = 0.2,
        bin_size: float = 0.5,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
        tolerance: float = 0.1,
    ) -> None:
        super().__init__(
            g_ref=None,
            speed=speed,
            bin_size=bin_size,
            z_top=z_top,
            z_bottom=z_bottom,
            tolerance=tolerance,
        )
        self.reprofile_period = check_positive(reprofile_period, "reprofile_period")
        self.min_band = check_positive(min_band, "min_band", allow_zero=True)

    def _needs_profile(self) -> bool:
        return True

    def _begin(self, t: float, z: float, first: BinnedLeg | None) -> None:
        assert first is not None  # the band tracker always starts with a profile
        self._mean = float(first.gradient.mean()) if first.size else math.inf
        top, bottom = first.layer(self._mean, self.bin_size / 2)
        if not bottom - top >= self.min_band:
            mid = (top + bottom) / 2 if math.isfinite(top) else (self.z_top + self.z_bottom) / 2
            top, bottom = mid - self.min_band / 2, mid + self.min_band / 2
        self._top = max(top, self.z_top)
        self._bottom = min(bottom, self.z_bottom)
        up = z > (self._top + self._bottom) / 2
        self._go(self._top if up else self._bottom, not up)

    def _track(self, t: float, z: float, y: float) -> None:
        self.bins.add(z, y)
        if not self._leg_end(z):
            return
        leg = self._leg_done()
        peak_z, peak_g = leg.peak()
        if peak_g > self._mean:
            self.estimate = peak_z
        if not peak_g > self._mean or t - self.t_profile >= self.reprofile_period:
            self._start_profile(t, z)
            return
        self._go(self._top if self.down else self._bottom, not self.down)
