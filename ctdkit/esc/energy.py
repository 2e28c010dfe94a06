r"""Energy block: Blue Robotics T100 power as a function of thrust (thesis §6.7).

The published T100 chart (``../shared/data/t100/t100_data.csv``: thrust [N] and
electrical power at 12 V [W] per PWM step) is fitted by least squares with a
cubic in the thrust magnitude, separately for forward (thrust > 0) and reverse
(thrust < 0) operation:

.. math::

    P_1(f) = c_0 + c_1 |f| + c_2 f^2 + c_3 |f|^3 \quad [\mathrm{W}],\ f\ [\mathrm{N}]

The profiler has four T100 thrusters pushing along its axis.  With ``n``
thrusters **sharing the vertical force equally**, each gives ``F/n`` in the same
direction (forward for a downward force F > 0, reverse for F < 0), so the
vehicle draws ``P(F) = n·P_1(F/n)``.  Energy is ``E = ∫ P(F(t)) dt``.

The default ``n = 1`` (``ESCConfig.thrusters``) is the thesis's model
(fig. 6.29: the controller force goes through one fitted T100 curve).  With
``n = 4`` the idle draw of four thrusters (4·c₀ ≈ 0.5–4.6 W, from the fit's
intercepts) dominates slow missions.

**Table 6.2** (2500 s on the eq. 6.2 parabola, table 6.3 otherwise, Δt = 1 ms;
thesis 4011 / 5851 / 29920 J at T = 90 / 30 / 10 s, 56 / 131 / 385 crossings).
Measured with this curve (:func:`ctdkit.esc.energy_table.table_6_2`; crossings
56 / 131 / 384 in every case, energies the same to < 0.1 % for seeds 0–2):

===================================  =====================  ===================
model                                E(90 / 30 / 10 s) [J]  vs thesis [%]
===================================  =====================  ===================
this cubic, σ = 0                    2266 / 3896 / 25325    −44 / −33 / −15
this cubic, σ = 0.004 °C             4106 / 4896 / 25540    +2 / −16 / −15
this cubic, σ = 0.0045 °C            4401 / 5141 / 25598    +10 / −12 / −14
chart interpolated, σ = 0            2792 / 4967 / 24634    −30 / −15 / −18
chart interpolated, σ = 0.004 °C     4976 / 5816 / 24915    +24 / −1 / −17
cubic via 0.48 W idle, σ = 0.004 °C  3805 / 4630 / 25556    −5 / −21 / −15
===================================  =====================  ===================

(σ per sensor; 0.004 °C, a CTD thermistor's accuracy class, is the default of
:func:`ctdkit.esc.energy_table.table_6_2` and of ``ctdkit reproduce``; "chart
interpolated": the T100 table linearly interpolated; "cubic via 0.48 W idle":
a cubic per direction through the chart's mean zero-thrust power.)

The thesis's final scheme adds sensor noise (§6.8) without giving σ; noise
makes the controller force jitter, which costs energy mostly in the slow
missions.  With this curve all three energies are within 15 % of the thesis
for σ between 0.0042 and 0.0048 °C (+5…+14 / −15…−10 / −14.6…−14.3 %), and
for no other σ.  E(10 s) is the binding figure: it is set by the ≈ 3 N rms
force of the 10 s dither itself, which no noise level changes much, and every
curve consistent with the published chart (the cubic, the chart interpolated,
a cubic through the chart's idle power) gives 13.7–18 % less than the thesis
(σ from 0 to 0.006 °C).  The thesis's three energies are reproduced to 0.4 %
by 1.13 × (this curve's noise-free energy) + 0.58 W × 2500 s, i.e. a power
curve 13 % above the chart plus a 0.58 W constant draw; a curve 13 % above
the published chart is not consistent with it, so the remaining −14 % at
T = 10 s is the model's known limit.  A single polynomial in signed thrust
(degree 2–4, fitted to both directions at once) overshoots the idle power by
14–23 W and gives +250…+480 % at T = 90 s.

The coefficients are computed by ``datasets/fit_t100.py`` (which calls
:func:`fit_power_curve`) and stored in :data:`T100_FORWARD` and
:data:`T100_REVERSE`; ctdkit does not read the CSV at run time.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_same_shape

__all__ = [
    "N_THRUSTERS",
    "T100_FORWARD",
    "T100_MAX_THRUST",
    "T100_REVERSE",
    "energy",
    "fit_power_curve",
    "fit_t100",
    "load_t100_table",
    "power",
]


#: Number of thrusters sharing the vertical force.
N_THRUSTERS = 4
#: Largest thrust of the T100 table, forward and reverse [N]; the power curve is
#: held at its value there for larger thrust per thruster (no extrapolation).
T100_MAX_THRUST = (24.6949, 17.3399)
#: (c0, c1, c2, c3) of one T100, forward thrust [W, W/N, W/N², W/N³]; from datasets/fit_t100.py.
T100_FORWARD = (0.11807, 2.1901, 0.10299, 0.0023465)
#: (c0, c1, c2, c3) of one T100, reverse thrust; from datasets/fit_t100.py.
T100_REVERSE = (1.1612, 2.4872, 0.47428, -0.0046923)


def fit_power_curve(thrust: ArrayLike, power: ArrayLike) -> tuple[float, float, float, float]:
    """Least-squares cubic ``P = c0 + c1|f| + c2 f² + c3|f|³`` of power on thrust.

    Parameters
    ----------
    thrust : array_like
        Thrust of one thruster [N] (one direction; the sign is ignored).
    power : array_like
        Electrical power [W].

    Returns
    -------
    tuple of float
        ``(c0, c1, c2, c3)``.

    Examples
    --------
    >>> f = np.linspace(0, 10, 11)
    >>> [round(c, 6) for c in fit_power_curve(f, 1 + 2 * f + 0.5 * f**2)]
    [1.0, 2.0, 0.5, 0.0]
    """
    f = np.abs(as_float_array(thrust, "thrust", ndim=1, min_size=4))
    p = as_float_array(power, "power", ndim=1)
    check_same_shape(thrust=f, power=p)
    design = np.vander(f, 4, increasing=True)
    coef, *_ = np.linalg.lstsq(design, p, rcond=None)
    return tuple(float(c) for c in coef)  # type: ignore[return-value]


def fit_t100(
    pwm: ArrayLike, thrust: ArrayLike, power: ArrayLike
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Fit forward (PWM > 1500 µs) and reverse (PWM < 1500 µs) curves of the T100 table.

    Returns
    -------
    tuple
        ``(forward, reverse)`` coefficient tuples of :func:`fit_power_curve`.
    """
    pwm = as_float_array(pwm, "pwm", ndim=1)
    thrust = as_float_array(thrust, "thrust", ndim=1)
    power = as_float_array(power, "power", ndim=1)
    check_same_shape(pwm=pwm, thrust=thrust, power=power)
    fwd, rev = pwm > 1500, pwm < 1500
    return fit_power_curve(thrust[fwd], power[fwd]), fit_power_curve(thrust[rev], power[rev])


def load_t100_table(path: str | os.PathLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Read the T100 CSV (``#`` comment lines, then ``pwm_us,…,thrust_N,power_W_12V``).

    Returns
    -------
    tuple of numpy.ndarray
        PWM [µs], thrust [N] and power [W] columns.
    """
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and ln[0] != "#"]
    names = [n.strip() for n in lines[0].split(",")]
    for need in ("pwm_us", "thrust_N", "power_W_12V"):
        if need not in names:
            raise ValueError(f"{path}: column {need!r} missing; found {names}")
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    col = {n: rows[:, i] for i, n in enumerate(names)}
    return col["pwm_us"], col["thrust_N"], col["power_W_12V"]


def coefficient_vector() -> FloatArray:
    """The 8 stored coefficients (forward then reverse), as used by the kernel."""
    return np.array([*T100_FORWARD, *T100_REVERSE], dtype=np.float64)


def power(force: ArrayLike, thrusters: int = 1) -> FloatArray:
    """Electrical power [W] of ``thrusters`` T100s sharing the vertical force ``force`` [N].

    Examples
    --------
    >>> round(float(power(0.0, thrusters=4)), 3)   # four idle thrusters (forward c0)
    0.472
    >>> bool(power(8.0) > power(4.0) > power(0.5))
    True
    """
    f = as_float_array(force, "force")
    n = int(thrusters)
    if not 1 <= n <= N_THRUSTERS:
        raise ValueError(f"thrusters must be 1…{N_THRUSTERS}; found {thrusters!r}")
    g = np.minimum(np.abs(f) / n, np.where(f >= 0, T100_MAX_THRUST[0], T100_MAX_THRUST[1]))
    c = np.where(f[..., None] >= 0, np.array(T100_FORWARD), np.array(T100_REVERSE))
    return n * (c[..., 0] + g * (c[..., 1] + g * (c[..., 2] + g * c[..., 3])))


def energy(time: ArrayLike, force: ArrayLike, thrusters: int = 1) -> float:
    """Energy ``∫ P(F) dt`` [J] by the trapezoidal rule over a sampled force record.

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 101)
    >>> round(energy(t, np.zeros_like(t)), 3)
    1.181
    """
    t = as_float_array(time, "time", ndim=1)
    p = power(force, thrusters)
    check_same_shape(time=t, power=p)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
