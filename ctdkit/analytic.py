r"""Analytic temperature profiles with known truth (the thesis's test profiles).

Every profile is a frozen dataclass with exact ``temperature(z, t)`` [°C] and
``gradient(z, t)`` = −dT/dz [°C/m] (positive where temperature falls with
depth, the thesis's sign), the true depth and value of the maximum gradient,
and its parameters.  Static profiles ignore ``t``.  They are pure numpy and are
used by :mod:`ctdkit.datasets`, the spacing study and the ESC replay.

=====================  ==================================================  ==========
name                   gradient −dT/dz [°C/m]                              thesis
=====================  ==================================================  ==========
``thesis-parabola``    −((z−15)² − 15²)/1000                                eq. 6.2–6.3
``gaussian``           g·exp(−(z−z₀)²/(2σ²))                                §7.1.2
``asymmetric``         g·(1 − ((z−z₀)/h)²), h = h_above / h_below, ≥ 0       §7.1.3
``time-varying``       −(a(t)z² + b(t)z + c(t))/1000, a, b, c quadratic     eq. 7.1–7.5
``tanh``               tanh sigmoid between two linear layers               ch. 4–5
``logistic``           logistic sigmoid between two linear layers           ch. 4–5
=====================  ==================================================  ==========
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import special

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array

__all__ = [
    "AnalyticProfile",
    "AsymmetricParabolaProfile",
    "GaussianProfile",
    "ParabolaProfile",
    "SigmoidProfile",
    "TimeVaryingParabolaProfile",
    "parabola_cap_integral",
    "sigmoid",
]


class AnalyticProfile:
    """Interface of the analytic profiles (see the module docstring)."""

    name: str = "analytic"
    #: True when ``temperature``/``gradient`` depend on time.
    time_varying: bool = False

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:
        """In-situ temperature [°C] at depth ``z`` [m] and time ``t`` [s]."""
        raise NotImplementedError

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:
        """Vertical gradient −dT/dz [°C/m] at depth ``z`` [m] and time ``t`` [s]."""
        raise NotImplementedError

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:
        """Depth of the maximum of −dT/dz [m]."""
        raise NotImplementedError

    def max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:
        """Maximum of −dT/dz [°C/m]."""
        return self.gradient(self.z_max_gradient(t), t)

    def parameters(self) -> dict[str, float]:
        """The profile's parameters, by name."""
        items = asdict(self).items()  # type: ignore[call-overload]
        return {k: float(v) for k, v in items if isinstance(v, (int, float, np.floating))}


@dataclass(frozen=True)
class ParabolaProfile(AnalyticProfile):
    r"""Parabolic gradient, the thesis's test profile (eq. 6.2–6.3).

    .. math::

        -\frac{dT}{dz} = -\frac{a z^2 + b z + c}{1000},\qquad
        T(z) = \frac{a z^3/3 + b z^2/2 + c z}{1000} + T_0

    The defaults (``a = 1``, ``b = −30``, ``c = 0``, ``T0 = 30``) give the thesis
    profile: peak 0.225 °C/m at 15 m, T(0) = 30 °C, T(30) = 25.5 °C.

    Parameters
    ----------
    a, b, c : float
        Coefficients of the quadratic [per mille °C m⁻³, m⁻², m⁻¹].
    t0 : float
        Surface temperature [°C].

    Examples
    --------
    >>> p = ParabolaProfile()
    >>> float(p.z_max_gradient()), float(p.max_gradient())
    (15.0, 0.225)
    """

    a: float = 1.0
    b: float = -30.0
    c: float = 0.0
    t0: float = 30.0
    name: str = "thesis-parabola"

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        return (self.a * z**3 / 3 + self.b * z**2 / 2 + self.c * z) / 1000.0 + self.t0

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        return -(self.a * z**2 + self.b * z + self.c) / 1000.0

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        return np.asarray(-self.b / (2.0 * self.a))


@dataclass(frozen=True)
class GaussianProfile(AnalyticProfile):
    r"""Gaussian gradient peak (thesis §7.1.2, fig. 7.3).

    .. math::

        -\frac{dT}{dz} = g\,e^{-(z-z_0)^2/(2\sigma^2)},\qquad
        T(z) = T_0 - g\sigma\sqrt{\pi/2}\,
        \left[\operatorname{erf}\frac{z-z_0}{\sigma\sqrt2}
        - \operatorname{erf}\frac{-z_0}{\sigma\sqrt2}\right]

    The thesis does not print its parameters.  The defaults keep the parabola's
    peak (0.225 °C/m at 15 m) and take σ = 5 m from the thesis's own remark that
    a 2.6 m excursion changes the Gaussian gradient by ≈ 0.03 °C/m (§7.1.2):
    0.225·(1 − exp(−2.6²/50)) = 0.028 °C/m.

    Examples
    --------
    >>> p = GaussianProfile()
    >>> round(float(p.max_gradient() - p.gradient(15 - 2.6)), 3)
    0.028
    """

    g: float = 0.225
    z0: float = 15.0
    sigma: float = 5.0
    t0: float = 30.0
    name: str = "gaussian"

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        return self.g * np.exp(-((z - self.z0) ** 2) / (2 * self.sigma**2))

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        s = self.sigma * np.sqrt(2.0)
        k = self.g * self.sigma * np.sqrt(np.pi / 2.0)
        return self.t0 - k * (special.erf((z - self.z0) / s) - special.erf(-self.z0 / s))

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        return np.asarray(self.z0)


def parabola_cap_integral(u: ArrayLike) -> FloatArray:
    """Integral of the parabolic cap ``1 − s²`` from 0 to ``u``, with ``u`` clipped to [−1, 1].

    The temperature drop across part of a parabolic gradient layer of half-width
    h is ``g·h·parabola_cap_integral(u)`` with ``u`` the scaled depth ``(z − z0)/h``.

    Examples
    --------
    >>> float(parabola_cap_integral(1.0)), float(parabola_cap_integral(3.0))
    (0.6666666666666667, 0.6666666666666667)
    """
    u = np.clip(u, -1.0, 1.0)
    return u - u**3 / 3.0


#: Former private name of :func:`parabola_cap_integral` (``ctdkit.thermocline`` still uses it).
_cap = parabola_cap_integral


@dataclass(frozen=True)
class AsymmetricParabolaProfile(AnalyticProfile):
    r"""Asymmetric parabolic gradient (thesis §7.1.3, fig. 7.6).

    .. math::

        -\frac{dT}{dz} = g\,\max\!\left(0,\ 1 - \left(\frac{z-z_0}{h}\right)^2\right),\quad
        h = h_\text{above}\ (z < z_0),\ h_\text{below}\ (z \ge z_0)

    The defaults (peak 0.225 °C/m at 12 m, zero at the surface and at 20 m) make
    the side above the peak broad and flat, as the thesis describes ("from 8 m
    the variation is minimal up to the depth of the maximum").

    Examples
    --------
    >>> p = AsymmetricParabolaProfile()
    >>> float(p.z_max_gradient()), float(p.gradient(20.0))
    (12.0, 0.0)
    """

    g: float = 0.225
    z0: float = 12.0
    h_above: float = 12.0
    h_below: float = 8.0
    t0: float = 30.0
    name: str = "asymmetric"

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        h = np.where(z < self.z0, self.h_above, self.h_below)
        return self.g * np.maximum(0.0, 1.0 - ((z - self.z0) / h) ** 2)

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        ua = (np.minimum(z, self.z0) - self.z0) / self.h_above
        ub = (np.maximum(z, self.z0) - self.z0) / self.h_below
        g_int = self.h_above * (
            parabola_cap_integral(ua) - parabola_cap_integral(np.asarray(-self.z0 / self.h_above))
        )
        g_int = g_int + self.h_below * parabola_cap_integral(ub)
        return self.t0 - self.g * g_int

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        return np.asarray(self.z0)


#: (a, b, c) of the three parabolas the time-varying field passes through.
TIME_VARYING_PROFILES = ((1.25, -30.0, 0.0), (1.0, -30.0, 0.0), (0.8, -28.8, 0.0))


@dataclass(frozen=True)
class TimeVaryingParabolaProfile(AnalyticProfile):
    r"""Time-varying parabolic thermocline (thesis eq. 7.1–7.5, fig. 7.8–7.9).

    .. math::

        -\frac{dT}{dz}(z,t) = -\frac{a(t)z^2 + b(t)z + c(t)}{1000},\quad
        a(t) = a_1 + a_2 t + a_3 t^2\ \text{(same for b, c)}

    The coefficients are the quadratics in t through three parabolas at
    ``t = 0``, ``duration/2`` and ``duration`` (thesis: 0, 1500, 3000 s).  The
    thesis does not print them; the defaults (:data:`TIME_VARYING_PROFILES`) move
    the peak from 0.180 °C/m at 12 m through the thesis parabola (0.225 °C/m at
    15 m) to 0.259 °C/m at 18 m.  Time is clipped to ``[0, duration]``.

    Temperature is ``T = (a z³/3 + b z²/2 + c z)/1000 + T0``, the sign of eq. 6.3;
    eq. 7.2 as printed has the opposite sign, which would make T increase with
    depth while eq. 7.1's gradient says it falls.

    Examples
    --------
    >>> p = TimeVaryingParabolaProfile()
    >>> [float(p.z_max_gradient(t)) for t in (0, 1500, 3000)]
    [12.0, 15.0, 18.0]
    """

    duration: float = 3000.0
    t0: float = 30.0
    profiles: tuple = TIME_VARYING_PROFILES
    name: str = "time-varying"
    time_varying = True

    def coefficients(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Coefficients ``a(t), b(t), c(t)`` of eq. 7.3–7.5."""
        t = np.clip(as_float_array(t, "t"), 0.0, self.duration)
        knots = np.array([0.0, self.duration / 2, self.duration])
        p = np.asarray(self.profiles, dtype=np.float64)  # (3 times, 3 coefficients)
        out = []
        for j in range(3):
            poly = np.polyfit(knots, p[:, j], 2)
            out.append(np.polyval(poly, t))
        return out[0], out[1], out[2]

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        a, b, c = self.coefficients(t)
        return -(a * z**2 + b * z + c) / 1000.0

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        a, b, c = self.coefficients(t)
        return (a * z**3 / 3 + b * z**2 / 2 + c * z) / 1000.0 + self.t0

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        a, b, _ = self.coefficients(t)
        return -b / (2.0 * a)

    def parameters(self) -> dict[str, float]:  # noqa: D102
        flat = {
            f"{k}{i + 1}": v
            for i, abc in enumerate(self.profiles)
            for k, v in zip("abc", abc, strict=True)
        }
        return {"duration": self.duration, "t0": self.t0, **flat}


def sigmoid(x: ArrayLike, kind: str) -> tuple[FloatArray, FloatArray]:
    r"""Sigmoid ``s(x)`` rising from 0 to 1 and its derivative ``ds/dx``.

    ``s = (1 + tanh x)/2`` for ``kind='tanh'``, ``s = 1/(1 + e^{-x})`` for
    ``kind='logistic'``; shared by :class:`SigmoidProfile` and the fitted
    sigmoid models of :mod:`ctdkit.thermocline`.

    Examples
    --------
    >>> [float(v) for v in sigmoid(0.0, "tanh")]
    [0.5, 0.5]
    """
    x = np.asarray(x, dtype=np.float64)
    if kind == "tanh":
        th = np.tanh(x)
        return 0.5 * (1 + th), 0.5 * (1 - th**2)
    s = special.expit(x)
    return s, s * (1 - s)


@dataclass(frozen=True)
class SigmoidProfile(AnalyticProfile):
    r"""Ideal profile: two linear layers joined by a sigmoid thermocline (thesis ch. 4–5).

    .. math::

        T(z) = T_0 - \left[(1-s)\,g_\text{mixed} + s\,g_\text{deep}\right] z - \Delta T\, s(z)

    with ``s = (1 + tanh((z − z₀)/h))/2`` (``kind='tanh'``) or
    ``s = 1/(1 + exp(−(z − z₀)/h))`` (``kind='logistic'``).  The thermocline
    span is the depth range over which ``s`` rises from 5 % to 95 %:
    ``2·atanh(0.9)·h ≈ 2.944·h`` (tanh) and ``2·ln(19)·h ≈ 5.889·h`` (logistic).

    Parameters
    ----------
    kind : {'tanh', 'logistic'}
        Sigmoid shape.
    z0 : float
        Centre of the thermocline (depth of the maximum gradient when the layer
        gradients are equal) [m].
    h : float
        Sigmoid scale [m].
    delta_t : float
        Temperature drop across the thermocline [°C].
    t0 : float
        Surface temperature [°C].
    g_mixed, g_deep : float
        −dT/dz of the mixed and deep layers [°C/m].

    Examples
    --------
    >>> p = SigmoidProfile.from_span("tanh", 3.5)
    >>> round(float(p.span), 2), float(p.z_max_gradient())
    (3.5, 15.0)
    """

    kind: str = "tanh"
    z0: float = 15.0
    h: float = 1.0
    delta_t: float = 5.0
    t0: float = 20.0
    g_mixed: float = 0.01
    g_deep: float = 0.01

    def __post_init__(self) -> None:
        if self.kind not in ("tanh", "logistic"):
            raise ValueError(f"kind must be 'tanh' or 'logistic'; found {self.kind!r}")
        if not np.all(np.asarray(self.h) > 0):
            raise ValueError(f"h must be > 0 [m]; found {self.h!r}")

    @property
    def name(self) -> str:  # type: ignore[override]
        """Name of the profile (its sigmoid kind)."""
        return self.kind

    @staticmethod
    def span_factor(kind: str) -> float:
        """Span / h for the 5 %–95 % definition of the thermocline span."""
        return 2 * np.arctanh(0.9) if kind == "tanh" else 2 * np.log(19.0)

    @classmethod
    def from_span(cls, kind: str, span: float, **kwargs: float) -> SigmoidProfile:
        """Profile whose 5–95 % thermocline span is ``span`` [m]."""
        return cls(kind=kind, h=span / cls.span_factor(kind), **kwargs)

    @property
    def span(self) -> float:
        """Thermocline span (5 %–95 % of the sigmoid) [m]."""
        return float(self.h * self.span_factor(self.kind))

    def _s(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        s, ds = sigmoid((z - self.z0) / self.h, self.kind)
        return s, ds / self.h

    def temperature(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        s, _ = self._s(z)
        return self.t0 - ((1 - s) * self.g_mixed + s * self.g_deep) * z - self.delta_t * s

    def gradient(self, z: ArrayLike, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        z = as_float_array(z, "z")
        s, ds = self._s(z)
        return (
            (1 - s) * self.g_mixed
            + s * self.g_deep
            + ds * (self.delta_t + (self.g_deep - self.g_mixed) * z)
        )

    def z_max_gradient(self, t: ArrayLike = 0.0) -> FloatArray:  # noqa: D102
        if self.g_deep == self.g_mixed:
            return np.asarray(self.z0)
        from scipy.optimize import minimize_scalar

        res = minimize_scalar(
            lambda z: -float(self.gradient(z)),
            bounds=(self.z0 - 3 * self.h, self.z0 + 3 * self.h),
            method="bounded",
            options={"xatol": 1e-10},
        )
        return np.asarray(res.x)

    def parameters(self) -> dict[str, float]:  # noqa: D102
        return {**super().parameters(), "span": float(self.span)}
