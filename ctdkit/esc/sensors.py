"""Sensors block: the vertical gradient from temperature sensors on the profiler (numpy only).

Two sensors at ``z ∓ dist`` around the centre of mass give (thesis §6.8)
``y = −(T2 − T1)/(Z2 − Z1)``, positive in a thermocline; with more sensors
(``ESCConfig.n_sensors``) the least-squares slope, whose weights are
:func:`ctdkit.slopes.slope_weights` (the one home of the least-squares sensor
slope).  The compiled closed loop applies the same weights at every step
(:func:`ctdkit.esc.plant.measured_gradient`); this is the array version.
"""

from __future__ import annotations

from ctdkit._typing import ArrayLike, FloatArray, SeedLike
from ctdkit._validation import as_float_array, make_rng
from ctdkit.slopes import slope_weights

__all__ = ["sensor_gradient"]


def sensor_gradient(
    temperature: ArrayLike,
    offsets: ArrayLike,
    *,
    noise: float = 0.0,
    rng: SeedLike = None,
) -> FloatArray:
    """Measured gradient −dT/dz [°C/m] from sensors at ``offsets`` below the CM.

    Parameters
    ----------
    temperature : array_like
        Temperature of each sensor [°C], shape ``(..., n_sensors)``.
    offsets : array_like
        Depth of each sensor relative to the centre of mass [m], ``(n_sensors,)``,
        e.g. ``(-0.5, 0.5)``.
    noise : float, default 0
        Standard deviation of Gaussian noise added to each sensor [°C].
    rng : int or Generator, optional
        Seed of the noise.

    Returns
    -------
    numpy.ndarray
        −(least-squares slope of T on depth); for two sensors −(T2 − T1)/(Z2 − Z1).

    Examples
    --------
    >>> float(sensor_gradient([20.0, 19.8], [-0.5, 0.5]))
    0.2
    """
    t = as_float_array(temperature, "temperature", min_size=2)
    dz = as_float_array(offsets, "offsets", ndim=1, min_size=2)
    if t.shape[-1] != dz.size:
        raise ValueError(
            f"temperature has {t.shape[-1]} sensors along its last axis but offsets has {dz.size}"
        )
    if noise > 0:
        t = t + make_rng(rng).normal(0.0, noise, t.shape)
    return -(t @ slope_weights(dz))
