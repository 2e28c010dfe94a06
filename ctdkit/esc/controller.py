"""The step-by-step ESC controller a vehicle's own software can run (numpy only).

One call of :meth:`ESCController.step` per gradient sample returns the depth
reference.  It runs :func:`ctdkit.esc.update.esc_step`, the same update the
fast replay loop uses, so a replay and a vehicle running this object give the
same numbers.
"""

from __future__ import annotations

import numpy as np

from ctdkit._typing import ArrayLike
from ctdkit._validation import as_float_array
from ctdkit.esc.config import ESCConfig
from ctdkit.esc.update import P, S, esc_step, parameter_vector

__all__ = ["ESCController", "highpass_response", "parameter_vector"]


def highpass_response(omega: ArrayLike, omega_h: float) -> np.ndarray:
    """Frequency response ``jω/(jω + ω_h)`` of the ESC high-pass filter (thesis fig. 6.7).

    Parameters
    ----------
    omega : array_like
        Frequencies ω [rad/s].
    omega_h : float
        Cut-off ω_h [rad/s] (``ESCConfig.cutoff``: ω/10 by default).

    Returns
    -------
    numpy.ndarray of complex
        Gain ``abs(H)`` and phase ``angle(H)`` give the Bode diagram.

    Examples
    --------
    >>> h = highpass_response(0.2094, 0.02094)   # one decade above the cut-off
    >>> round(float(np.degrees(np.angle(h))), 2), round(float(abs(h)), 4)
    (5.71, 0.995)
    """
    s = 1j * as_float_array(omega, "omega")
    return s / (s + float(omega_h))


class ESCController:
    """Extremum seeking controller of the depth of maximum gradient (thesis fig. 6.24).

    Parameters
    ----------
    config : ESCConfig
        Gains, amplitudes, frequency, limits and step Δt (the sample interval
        the vehicle calls :meth:`step` at).
    z_hat : float
        Initial estimate Ẑ [m] (the depth where tracking starts); the
        moving-average buffer is filled with it.
    t_start : float, default 0
        Time the tracking starts [s]: the origin of the perturbation sines.

    Examples
    --------
    >>> c = ESCController(ESCConfig(dt=0.01), z_hat=10.0)
    >>> zref = c.step(0.2, 0.0)             # gradient sample [°C/m] at t = 0 s
    >>> round(zref, 3), round(c.z_hat, 3)
    (10.0, 10.0)
    """

    def __init__(self, config: ESCConfig, z_hat: float, t_start: float = 0.0) -> None:
        self.config = config
        self.params = parameter_vector(config)
        self.params[P.TSTART] = float(t_start)
        z = float(np.clip(z_hat, config.z_top, config.z_bottom))
        self.state = np.zeros(S.SIZE)
        self.state[S.ZHAT] = z
        self.state[S.ZMAF] = z
        self.state[S.ZREF] = z
        self.buffer = np.full(config.maf_length, z)
        self.state[S.MAFSUM] = z * self.buffer.size

    def step(self, y: float, t: float) -> float:
        """Update with the gradient ``y`` [°C/m] measured at time ``t`` [s]; return Zref [m]."""
        return float(esc_step(self.state, self.buffer, float(y), float(t), self.params))

    @property
    def z_hat(self) -> float:
        """Current estimate Ẑ of the depth of maximum gradient [m]."""
        return float(self.state[S.ZHAT])

    @property
    def z_hat_maf(self) -> float:
        """Moving average of Ẑ over one perturbation period [m]."""
        return float(self.state[S.ZMAF])

    @property
    def hpf(self) -> float:
        """High-pass filter output of the last gradient sample [°C/m] (fig. 6.8)."""
        return float(self.state[S.HP])

    @property
    def demodulated(self) -> float:
        """Demodulated signal ξ = A1 sin(ωt − Φ)·HPF of the last step [°C/m] (fig. 6.10)."""
        return float(self.state[S.XI])

    @property
    def zref(self) -> float:
        """Last depth reference [m]."""
        return float(self.state[S.ZREF])
