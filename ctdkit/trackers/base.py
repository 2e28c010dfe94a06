r"""The tracker interface and the pieces the yo-yo trackers share (pure numpy).

A *tracker* is the "depth reference" block of the thesis's fig. 2.7: a state
machine fed the vehicle's sensor stream one sample at a time — time ``t`` [s],
depth of the centre of mass ``z`` [m, positive down] and the two-sensor
gradient ``y = −(T2 − T1)/(Z2 − Z1)`` [°C/m] — that returns the next depth
reference [m] for the vehicle's position controller.  Every tracker in
:mod:`ctdkit.trackers` (the thesis ESC, the improved ESC and the three yo-yo
trackers of thesis §2.4) has this interface, so they all run in the same closed
loop on the same sensor stream (:func:`ctdkit.trackers.track`).  The
``step()`` methods of the built-in trackers are the reference of their compiled
twins in :mod:`ctdkit.trackers.kernels`, which :func:`~ctdkit.trackers.track`
runs (the tests hold both to the same trajectories); a subclass, or any other
tracker, runs through its own Python ``step()``.

The yo-yo trackers are built from three small parts defined here:

* :class:`LegBins` — bin-averages the gradient along the current leg (thesis
  §2.3: "the projects that look for a thermocline tracking divide the water
  column into a number of depth bins");
* :class:`Ramp` — a reference that moves at a constant vertical speed towards
  a target depth (a yo-yo leg), so that the PD controller never sees a step;
* :class:`FullProfile` — one full traverse between the mission limits that
  records a binned gradient profile (the "preliminary deep profile" of Petillo
  et al., the "full vertical profile to determine the parameters" of Cruz &
  Matos).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ctdkit._typing import FloatArray
from ctdkit._validation import check_positive

__all__ = ["TRACKERS", "BinnedLeg", "FullProfile", "LegBins", "Ramp", "Tracker", "check_limits"]

#: Names of the built-in trackers (:func:`ctdkit.trackers.make_tracker`), in table order.
TRACKERS: tuple[str, ...] = (
    "esc",
    "esc-newton",
    "esc-scan",
    "esc-profile",
    "esc-rescan",
    "threshold",
    "peak",
    "band",
)


def check_limits(z_top: float, z_bottom: float) -> tuple[float, float]:
    """Return the mission depth limits as floats, checking ``0 <= z_top < z_bottom``.

    Examples
    --------
    >>> check_limits(0.675, 30)
    (0.675, 30.0)
    """
    top = check_positive(z_top, "z_top", allow_zero=True)
    bottom = check_positive(z_bottom, "z_bottom")
    if not top < bottom:
        raise ValueError(
            f"z_top must be shallower than z_bottom; found z_top={top}, z_bottom={bottom}"
        )
    return top, bottom


class Tracker:
    """Interface of the thermocline trackers (see the module docstring).

    Subclasses implement :meth:`reset` and :meth:`step` and keep
    :attr:`estimate` (their current estimate of the depth of the maximum
    gradient [m], NaN while they have none) and :attr:`mode` (a short label of
    the state machine's state) up to date.
    """

    #: Name of the tracker in tables and on the command line.
    name: str = "tracker"
    #: Current estimate of the depth of the maximum gradient [m] (NaN: none yet).
    estimate: float = math.nan
    #: Label of the current state (e.g. ``"profile"``, ``"track"``).
    mode: str = ""
    #: Mission limits [m] (the reference never leaves them).
    z_top: float = 0.0
    z_bottom: float = 30.0
    #: True once :meth:`reset` has run (:meth:`step` refuses to run before).
    is_reset: bool = False

    def __init_subclass__(cls, **kwargs: object) -> None:
        """Wrap each subclass's ``reset``/``step`` so that ``step`` before ``reset`` is an error."""
        super().__init_subclass__(**kwargs)
        import functools

        if "reset" in cls.__dict__:
            reset = cls.__dict__["reset"]

            @functools.wraps(reset)
            def checked_reset(self: Tracker, t: float, z: float) -> None:
                reset(self, t, z)
                self.is_reset = True

            cls.reset = checked_reset  # type: ignore[method-assign]
        if "step" in cls.__dict__:
            step = cls.__dict__["step"]

            @functools.wraps(step)
            def checked_step(self: Tracker, t: float, z: float, y: float) -> float:
                if not self.is_reset:
                    raise RuntimeError(
                        f"{type(self).__name__}.step() before reset(): call reset(t, z) first"
                    )
                return step(self, t, z, y)

            cls.step = checked_step  # type: ignore[method-assign]

    def reset(self, t: float, z: float) -> None:
        """Start a run at time ``t`` [s] with the vehicle at depth ``z`` [m]."""
        raise NotImplementedError

    def step(self, t: float, z: float, y: float) -> float:
        """Consume one sensor sample; return the depth reference [m].

        Parameters
        ----------
        t : float
            Time [s].
        z : float
            Measured depth of the centre of mass [m].
        y : float
            Measured gradient −dT/dz [°C/m] (two-sensor difference).

        Returns
        -------
        float
            Depth reference for the position controller, within
            ``[z_top, z_bottom]`` [m].
        """
        raise NotImplementedError


@dataclass(frozen=True)
class BinnedLeg:
    """Binned gradient along one leg (or one full profile).

    Attributes
    ----------
    depth : numpy.ndarray
        Bin centres, sorted by depth [m].
    gradient : numpy.ndarray
        Mean measured gradient −dT/dz in each bin [°C/m].
    """

    depth: FloatArray
    gradient: FloatArray

    @property
    def size(self) -> int:
        """Number of bins."""
        return int(self.depth.size)

    def peak(self) -> tuple[float, float]:
        """Depth [m] and value [°C/m] of the largest binned gradient (NaN if empty).

        The depth is refined by the vertex of the parabola through the peak bin
        and its two neighbours (when they are adjacent bins).

        Examples
        --------
        >>> BinnedLeg(np.array([1.0, 2, 3]), np.array([0.2, 0.4, 0.2])).peak()
        (2.0, 0.4)
        >>> BinnedLeg(np.array([1.0, 2, 3]), np.array([0.1, 0.4, 0.1 + 0.1])).peak()
        (2.1, 0.4)
        """
        if self.size == 0:
            return math.nan, math.nan
        i = int(np.argmax(self.gradient))
        z, g = self.depth, self.gradient
        zp = float(z[i])
        if 0 < i < self.size - 1 and np.allclose(z[i + 1] - z[i], z[i] - z[i - 1]):
            curv = g[i - 1] - 2 * g[i] + g[i + 1]
            if curv < 0:
                zp += float(0.5 * (g[i - 1] - g[i + 1]) / curv * (z[i + 1] - z[i]))
        return zp, float(g[i])

    def layer(self, threshold: float, half_bin: float) -> tuple[float, float]:
        """Top and bottom [m] of the contiguous run of bins around the peak above ``threshold``.

        The bounds are the outer edges of the first and last bins of the run
        (``half_bin`` [m] beyond their centres).  NaN when the leg is empty.

        Examples
        --------
        >>> leg = BinnedLeg(np.array([1.0, 2, 3, 4, 5]), np.array([0.0, 0.2, 0.5, 0.3, 0.0]))
        >>> leg.layer(0.15, 0.5)
        (1.5, 4.5)
        """
        if self.size == 0:
            return math.nan, math.nan
        i = int(np.argmax(self.gradient))
        above = self.gradient > threshold
        lo = i
        while lo > 0 and above[lo - 1]:
            lo -= 1
        hi = i
        while hi < self.size - 1 and above[hi + 1]:
            hi += 1
        return float(self.depth[lo] - half_bin), float(self.depth[hi] + half_bin)


class LegBins:
    """Bin-average the measured gradient by depth along a leg.

    Parameters
    ----------
    bin_size : float
        Height of a depth bin [m]; bins are ``[k·bin_size, (k+1)·bin_size)``.

    Notes
    -----
    :meth:`add` returns the mean of a bin when the vehicle leaves it (the
    value a real-time implementation can act on), ``None`` otherwise.

    Examples
    --------
    >>> bins = LegBins(1.0)
    >>> [bins.add(z, g) for z, g in [(0.2, 1.0), (0.7, 3.0), (1.1, 5.0)]]
    [None, None, (0.5, 2.0)]
    >>> bins.leg().depth
    array([0.5, 1.5])
    """

    def __init__(self, bin_size: float) -> None:
        self.bin_size = check_positive(bin_size, "bin_size")
        self.clear()

    def clear(self) -> None:
        """Forget the current leg."""
        self._sums: dict[int, list[float]] = {}
        self._current: int | None = None

    def add(self, z: float, y: float) -> tuple[float, float] | None:
        """Add a sample; return ``(bin centre, bin mean)`` of a bin just left, else None.

        A sample with a non-finite depth or gradient is ignored.
        """
        if not (math.isfinite(z) and math.isfinite(y)):
            return None
        k = math.floor(z / self.bin_size)
        done = None
        if self._current is not None and k != self._current:
            s = self._sums[self._current]
            done = ((self._current + 0.5) * self.bin_size, s[0] / s[1])
        self._current = k
        s = self._sums.setdefault(k, [0.0, 0])
        s[0] += y
        s[1] += 1
        return done

    def leg(self) -> BinnedLeg:
        """The binned gradient of the current leg so far, sorted by depth."""
        keys = sorted(self._sums)
        depth = (np.array(keys, dtype=np.float64) + 0.5) * self.bin_size
        grad = np.array([self._sums[k][0] / self._sums[k][1] for k in keys], dtype=np.float64)
        return BinnedLeg(depth, grad)


class Ramp:
    """A depth reference moving at constant vertical speed towards a target.

    Parameters
    ----------
    speed : float
        Vertical speed of the reference [m/s].
    z_top, z_bottom : float
        Limits the reference never leaves [m].

    Examples
    --------
    >>> r = Ramp(0.5, 0.0, 30.0)
    >>> r.reset(0.0, 10.0)
    >>> r.go(20.0)
    >>> [r.advance(t) for t in (1.0, 2.0)]
    [10.5, 11.0]
    """

    def __init__(self, speed: float, z_top: float, z_bottom: float) -> None:
        self.speed = check_positive(speed, "speed")
        self.z_top, self.z_bottom = check_limits(z_top, z_bottom)
        self.reset(0.0, z_top)

    def reset(self, t: float, z: float) -> None:
        """Put the reference at depth ``z`` [m] at time ``t`` [s], at rest."""
        self.t = float(t)
        self.zref = float(min(max(z, self.z_top), self.z_bottom))
        self.target = self.zref

    def go(self, target: float) -> None:
        """Move towards ``target`` [m] (clipped to the limits)."""
        self.target = float(min(max(target, self.z_top), self.z_bottom))

    @property
    def direction(self) -> int:
        """+1 descending, −1 ascending, 0 at the target."""
        return (self.target > self.zref) - (self.target < self.zref)

    def advance(self, t: float) -> float:
        """Move the reference to time ``t`` [s]; return it [m]."""
        step = self.speed * max(t - self.t, 0.0)
        self.t = float(t)
        if self.target > self.zref:
            self.zref = min(self.zref + step, self.target)
        else:
            self.zref = max(self.zref - step, self.target)
        return self.zref

    def arrived(self, z: float, tolerance: float) -> bool:
        """True when the reference is at its target and the vehicle within ``tolerance`` [m]."""
        return self.zref == self.target and abs(z - self.target) <= tolerance


class FullProfile:
    """One full traverse between the mission limits, recording the binned gradient.

    The vehicle first goes to the nearer limit, then traverses to the other
    one; :meth:`step` returns the reference, and :attr:`result` holds the
    binned gradient of the traverse once it is complete (``None`` before).

    Parameters
    ----------
    ramp : Ramp
        The tracker's reference generator (shared, so the motion is continuous).
    bin_size : float
        Depth-bin height [m].
    tolerance : float
        The vehicle has reached a limit when within this distance [m].
    """

    def __init__(self, ramp: Ramp, bin_size: float, tolerance: float) -> None:
        self.ramp = ramp
        self.bins = LegBins(bin_size)
        self.tolerance = tolerance
        self.result: BinnedLeg | None = None
        self._recording = False

    def start(self, z: float, top: float | None = None, bottom: float | None = None) -> None:
        """Begin the traverse from depth ``z`` [m] (between ``top`` and ``bottom`` if given)."""
        self.result = None
        self.bins.clear()
        top = self.ramp.z_top if top is None else max(top, self.ramp.z_top)
        bottom = self.ramp.z_bottom if bottom is None else min(bottom, self.ramp.z_bottom)
        near_top = abs(z - top) <= abs(bottom - z)
        self._first = top if near_top else bottom
        self._last = bottom if near_top else top
        self._recording = abs(z - self._first) <= self.tolerance
        self.ramp.go(self._last if self._recording else self._first)

    def step(self, t: float, z: float, y: float) -> float:
        """Advance the traverse by one sample; return the depth reference [m]."""
        if self._recording:
            self.bins.add(z, y)
            if self.ramp.arrived(z, self.tolerance):
                self.result = self.bins.leg()
                self._recording = False
        elif self.result is None and self.ramp.arrived(z, self.tolerance):
            self._recording = True
            self.ramp.go(self._last)
        return self.ramp.advance(t)

    @property
    def done(self) -> bool:
        """True once the traverse is complete."""
        return self.result is not None
