"""Thesis table 6.2 replayed: energy and crossings for each perturbation period (§6.7).

Kept apart from :mod:`ctdkit.esc.energy` (the T100 power model, a layer below
the closed loop) because it runs :func:`ctdkit.esc.replay`.  The module notes of
:mod:`ctdkit.esc.energy` give the energies for several σ and power models.
"""

from __future__ import annotations

import numpy as np

from ctdkit.esc.config import ESCConfig
from ctdkit.esc.replay import replay

__all__ = ["TABLE_6_2_NOISE", "table_6_2"]

#: Sensor noise [°C per sensor] of the thesis's final scheme (§6.8 adds noise without
#: giving σ): 0.004 °C, the accuracy class of a CTD thermistor (SBE 19plus: 0.005 °C),
#: chosen without looking at the energies.  With it this curve gives 4106 / 4896 / 25540 J
#: (+2 / −16 / −15 %); only σ in 0.0042–0.0048 °C would put all three within 15 %.
TABLE_6_2_NOISE = 0.004


def table_6_2(
    noise: float = TABLE_6_2_NOISE,
    *,
    periods: tuple[float, ...] = (90.0, 30.0, 10.0),
    rng: int = 0,
    dt: float = 1e-3,
) -> list[dict[str, float]]:
    """Replay thesis table 6.2: energy and crossings for each perturbation period.

    Table 6.3 parameters on the eq. 6.2 parabola for 2500 s with ω = 2π/T and
    Gaussian sensor noise ``noise`` [°C per sensor] (the thesis adds noise in
    its final scheme, §6.8, without giving σ; see the module notes for the
    figures at other σ).

    Parameters
    ----------
    noise : float, default TABLE_6_2_NOISE (0.004 °C)
        Sensor noise σ [°C].
    periods : tuple of float, default (90, 30, 10)
        Perturbation periods T [s].
    rng : int, default 0
        Seed of the noise.
    dt : float, default 1e-3
        Simulation step [s] (the thesis's).

    Returns
    -------
    list of dict
        One row per period: ``T_s``, ``omega``, ``energy_J``, ``crossings``.

    Examples
    --------
    >>> rows = table_6_2(periods=(30.0,), dt=1e-2)
    >>> rows[0]["crossings"], 4500 < rows[0]["energy_J"] < 5100  # 4771 J at dt = 10 ms
    (131, True)
    """
    rows = []
    for period in periods:
        cfg = ESCConfig(omega=2 * np.pi / period, noise=float(noise), dt=dt)
        m = replay("thesis-parabola", cfg, duration=2500.0, record_dt=1.0, rng=rng).metrics
        rows.append(
            {
                "T_s": float(period),
                "omega": float(cfg.omega),
                "energy_J": m.energy_J,
                "crossings": m.crossings,
            }
        )
    return rows
