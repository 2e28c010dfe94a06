r"""An improved extremum seeker: Newton steps on a local quadratic fitted online (pure numpy).

The thesis ESC (ch. 6) estimates the slope dG/dz of the gradient by
demodulating the high-passed gradient with a sine, and integrates it with a
fixed gain K_ζ: its speed is proportional to the peak's curvature times
A1·A2·K_ζ, so it is slow on broad thermoclines, erratic on sharp ones and
blind in a flat mixed layer (thesis §7.1; issue "tracker comparison").

:class:`NewtonESC` keeps the same perturbation ``Zref = sat(Ẑ + A2 sin ωt)``
but replaces the demodulation by a **recursive least-squares fit of a
quadratic** ``y ≈ c₀ + c₁ z + c₂ z²`` of the measured two-sensor gradient ``y``
on the *measured* depth ``z`` (so the vehicle's phase lag does not matter),
with exponential forgetting over about one perturbation period.  The fit's
curvature gives a Newton step whose speed does not depend on the peak's
sharpness or height:

* ``c₂ < 0`` and the vertex ``z* = −c₁/(2c₂)`` within ``trust`` of Ẑ: move Ẑ
  towards ``z*`` (``dẐ/dt = k_newton·(z* − Ẑ)``);
* otherwise (convex or flat fit, far from the peak): step ``trust`` uphill
  along the sign of the slope of a straight-line fit over the same window
  (whose sign, unlike the quadratic's slope, is right for any monotone
  gradient);
* slope below ``flat_gradient`` (a flat mixed layer: nothing to climb): sweep
  Ẑ through the water column (down first, reversing at the limits) until a
  slope appears.

``|dẐ/dt| ≤ v_max`` always, and Ẑ stays in ``[z_top + A2, z_bottom − A2]``
(inside the limits, so the perturbation is never clipped).
"""

from __future__ import annotations

import math

from ctdkit._validation import check_positive
from ctdkit.trackers.base import FullProfile, Ramp, Tracker, check_limits

__all__ = ["NewtonESC", "ProfiledNewtonESC"]


class NewtonESC(Tracker):
    r"""Extremum seeking with an online quadratic fit and Newton steps.

    Parameters
    ----------
    omega : float, default 0.25
        Perturbation frequency ω [rad/s] (T = 2π/ω ≈ 25 s; the thesis ESC
        uses 0.21).  Crossings of the max-gradient depth scale with ω.
    a2 : float, default 0.6
        Perturbation amplitude [m] (the vehicle's vertical half-excursion; the
        thesis ESC uses 1).  Thruster energy scales with A2·ω(ω + 0.1029);
        since the Newton step's speed does not depend on A2, a smaller and
        quicker dither gives more crossings for less energy.
    k_newton : float, default 0.15
        Rate of the Newton step [1/s]: near the peak the depth error decays as
        ``exp(−k_newton·t)``, whatever the peak's curvature.
    v_max : float, default 0.15
        Maximum speed of the estimate Ẑ [m/s].
    trust : float, default 2.0
        Trust radius of the quadratic fit [m]: the largest step the fit is
        believed for, and the step taken uphill when the fit is not concave.
    memory : float, optional
        Forgetting time constant of the least-squares fit [s]; default half a
        perturbation period π/ω (the fit then spans about one period).
    warmup : float, optional
        Time before the first step [s], while the fit fills; default half a
        period.
    flat_gradient : float, default 1e-6
        Straight-line slope × max(A2, 1 m) [°C/m] below which the water is taken as flat
        and Ẑ sweeps the column instead.
    z_top, z_bottom : float, default 0.675, 30
        Saturation limits of the reference [m].

    Notes
    -----
    The perturbation's phase starts at the :meth:`reset` time, so that the
    reference is continuous when the tracker takes over from another motion.
    The least-squares sums are exponentially weighted with
    ``λ = exp(−Δt/memory)`` per sample, taken about a fixed origin (the start
    depth) for conditioning.  :attr:`estimate` is Ẑ, which is smooth (no
    moving-average filter needed).  The slope sign is the only information
    used far from the peak, so the step there does not scale with the gradient
    magnitude either.

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(g=1.0, sigma=2.0)
    >>> trk = NewtonESC()
    >>> trk.reset(0.0, 10.0)
    >>> z = 10.0
    >>> for k in range(1, 9001):      # 90 s; a vehicle that follows the reference exactly
    ...     z = trk.step(k * 0.01, z, float(prof.gradient(z)))
    >>> abs(trk.estimate - 15.0) < 0.5
    True
    """

    name = "esc-newton"

    def __init__(
        self,
        *,
        omega: float = 0.25,
        a2: float = 0.6,
        k_newton: float = 0.15,
        v_max: float = 0.15,
        trust: float = 2.0,
        memory: float | None = None,
        warmup: float | None = None,
        flat_gradient: float = 1e-6,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
    ) -> None:
        self.z_top, self.z_bottom = check_limits(z_top, z_bottom)
        self.omega = check_positive(omega, "omega")
        self.a2 = check_positive(a2, "a2", allow_zero=True)
        if 2 * self.a2 >= self.z_bottom - self.z_top:
            raise ValueError(
                f"a2 must be less than half the depth range {self.z_bottom - self.z_top} m; "
                f"found {a2!r}"
            )
        self.k_newton = check_positive(k_newton, "k_newton")
        self.v_max = check_positive(v_max, "v_max")
        self.trust = check_positive(trust, "trust")
        period = 2 * math.pi / self.omega
        self.memory = period / 2 if memory is None else check_positive(memory, "memory")
        self.warmup = (
            period / 2 if warmup is None else check_positive(warmup, "warmup", allow_zero=True)
        )
        self.flat_gradient = check_positive(flat_gradient, "flat_gradient", allow_zero=True)

    def reset(self, t: float, z: float) -> None:  # noqa: D102
        lo, hi = self.z_top + self.a2, self.z_bottom - self.a2
        self._lo, self._hi = lo, hi
        self.estimate = float(min(max(z, lo), hi))
        self._origin = self.estimate
        self._t0 = self._t = float(t)
        self._sums = [0.0] * 8  # Σw, Σu, Σu², Σu³, Σu⁴, Σy, Σuy, Σu²y
        self._sweep = 1.0
        self.mode = "warmup"
        self.coefficients = (math.nan, math.nan, math.nan)

    def _fit(self) -> tuple[float, float, float] | None:
        """Solve the 3×3 weighted normal equations by Cramer's rule (None when singular)."""
        w, s1, s2, s3, s4, b0, b1, b2 = self._sums
        # cofactors of the symmetric moment matrix [[w, s1, s2], [s1, s2, s3], [s2, s3, s4]]
        c00 = s2 * s4 - s3 * s3
        c01 = s2 * s3 - s1 * s4
        c02 = s1 * s3 - s2 * s2
        c11 = w * s4 - s2 * s2
        c12 = s1 * s2 - w * s3
        c22 = w * s2 - s1 * s1
        det = w * c00 + s1 * c01 + s2 * c02
        if not abs(det) > 1e-12 * max(w, 1e-300) ** 3:
            return None
        return (
            (c00 * b0 + c01 * b1 + c02 * b2) / det,
            (c01 * b0 + c11 * b1 + c12 * b2) / det,
            (c02 * b0 + c12 * b1 + c22 * b2) / det,
        )

    def _target(self, c: tuple[float, float, float]) -> float:
        """Where Ẑ should go, from the fit ``c`` (about the origin)."""
        _, c1, c2 = c
        if c2 < 0:
            vertex = -c1 / (2 * c2) + self._origin
            if abs(vertex - self.estimate) <= self.trust:
                self.mode = "newton"
                return vertex
        w, su, su2, _, _, sy, suy, _ = self._sums
        slope = (w * suy - su * sy) / max(w * su2 - su * su, 1e-300)  # linear fit: sign is robust
        if abs(slope) * max(self.a2, 1.0) < self.flat_gradient:
            self.mode = "sweep"
            if self.estimate >= self._hi:
                self._sweep = -1.0
            elif self.estimate <= self._lo:
                self._sweep = 1.0
            return self.estimate + self._sweep * self.trust
        self.mode = "climb"
        return self.estimate + math.copysign(self.trust, slope)

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        dt = max(t - self._t, 0.0)
        self._t = t
        lam = math.exp(-dt / self.memory)
        u = z - self._origin
        u2 = u * u
        s = self._sums
        for i, v in enumerate((1.0, u, u2, u2 * u, u2 * u2, y, u * y, u2 * y)):
            s[i] = lam * s[i] + v
        if t - self._t0 >= self.warmup:
            c = self._fit()
            if c is not None:
                self.coefficients = c
                rate = self.k_newton * (self._target(c) - self.estimate)
                rate = min(max(rate, -self.v_max), self.v_max)
                self.estimate = min(max(self.estimate + rate * dt, self._lo), self._hi)
        ref = self.estimate + self.a2 * math.sin(self.omega * (t - self._t0))
        return min(max(ref, self.z_top), self.z_bottom)


class ProfiledNewtonESC(Tracker):
    r"""A profile first, then :class:`NewtonESC` from the profile's gradient peak.

    The search phase of the thesis mission (fig. 3.5: profiles, then ESC from a
    first reference) with the improved ESC: one traverse records the binned
    gradient, the vehicle moves to the depth of its largest bin, and Newton ESC
    starts there.  Slower to start than :class:`NewtonESC`, but it finds the
    largest maximum within the traverse on multi-peaked real profiles, where
    any local seeker started off the main peak climbs the nearest local
    maximum.

    With ``search_range=None`` the traverse spans the mission limits (tracker
    ``esc-profile``: (range + distance to the nearer limit)/``speed``); with a
    ``search_range`` r it spans ``[z0 − r, z0 + r]`` around the start depth z0
    (tracker ``esc-scan``: r = 6 m at 0.5 m/s, ≈ 30–40 s, enough for starts up
    to 5 m off the peak).

    Parameters
    ----------
    speed : float, default 0.2
        Vertical speed of the profile and of the transit [m/s].
    search_range : float, optional
        Half-height of a local traverse about the start depth [m]; default:
        the full range between the limits.
    bin_size : float, default 0.5
        Depth-bin height of the profile's gradient [m].
    tolerance : float, default 0.1
        Arrival tolerance at the limits and at the start depth [m].
    z_top, z_bottom : float, default 0.675, 30
        Limits [m].
    rescan : float, optional
        Repeat the traverse this long [s] after each hand-over to Newton ESC
        (for moving fields whose largest maximum can jump); default never.
    **newton : dict
        Options of :class:`NewtonESC` (``omega``, ``a2``, ``k_newton``, ...).

    Examples
    --------
    >>> from ctdkit.analytic import GaussianProfile
    >>> prof = GaussianProfile(g=1.0, sigma=2.0)
    >>> trk = ProfiledNewtonESC(z_bottom=20.0)
    >>> trk.reset(0.0, 10.0)
    >>> z = 10.0
    >>> for k in range(1, 2401):      # 240 s at 10 Hz, a vehicle that follows exactly
    ...     z = trk.step(k * 0.1, z, float(prof.gradient(z)))
    >>> trk.mode, abs(trk.estimate - 15.0) < 0.2
    ('newton', True)
    """

    name = "esc-profile"

    def __init__(
        self,
        *,
        speed: float = 0.2,
        search_range: float | None = None,
        bin_size: float = 0.5,
        tolerance: float = 0.1,
        z_top: float = 0.675,
        z_bottom: float = 30.0,
        rescan: float | None = None,
        **newton: float,
    ) -> None:
        self.z_top, self.z_bottom = check_limits(z_top, z_bottom)
        self.rescan = None if rescan is None else check_positive(rescan, "rescan")
        self.name = "esc-profile" if search_range is None else "esc-scan"
        self.search_range = (
            None if search_range is None else check_positive(search_range, "search_range")
        )
        self.newton = NewtonESC(z_top=self.z_top, z_bottom=self.z_bottom, **newton)
        self.tolerance = check_positive(tolerance, "tolerance")
        self.ramp = Ramp(speed, self.z_top, self.z_bottom)
        self.profile = FullProfile(self.ramp, bin_size, self.tolerance)

    def reset(self, t: float, z: float) -> None:  # noqa: D102
        self._scan(t, z, z)
        self.estimate = math.nan

    def _scan(self, t: float, z: float, zref: float) -> None:
        """Start a traverse (local or full) from the reference ``zref`` [m], vehicle at ``z``."""
        self.ramp.reset(t, zref)
        r = self.search_range
        self.profile.start(z, None if r is None else z - r, None if r is None else z + r)
        self.mode = "profile"

    def step(self, t: float, z: float, y: float) -> float:  # noqa: D102
        if self.mode == "profile":
            ref = self.profile.step(t, z, y)
            if self.profile.done:
                result = self.profile.result
                assert result is not None  # done
                peak = result.peak()[0]
                lo, hi = self.z_top + self.newton.a2, self.z_bottom - self.newton.a2
                self.estimate = peak
                self.ramp.go(min(max(peak, lo), hi) if math.isfinite(peak) else (lo + hi) / 2)
                self.mode = "transit"
            return ref
        if self.mode == "transit":
            ref = self.ramp.advance(t)
            if self.ramp.arrived(z, self.tolerance):
                self.newton.reset(t, self.ramp.zref)  # continuous reference
                self.mode = "newton"
                self._t_newton = t
            return ref
        ref = self.newton.step(t, z, y)
        self.estimate = self.newton.estimate
        if self.rescan is not None and t - self._t_newton >= self.rescan:
            self._scan(t, z, ref)  # look again: the largest maximum may have moved
        return ref
