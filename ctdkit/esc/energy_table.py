"""Thesis table 6.2 replayed: energy and crossings for each perturbation period (§6.7).

Kept apart from :mod:`ctdkit.esc.energy` (the T100 power model, a layer below
the closed loop) because it runs :func:`ctdkit.esc.replay`.  The module notes of
:mod:`ctdkit.esc.energy` give the energies for several σ and power models.
"""

from __future__ import annotations

import numpy as np

from ctdkit.esc.config import ESCConfig
from ctdkit.esc.replay import ReplayResult, replay

__all__ = ["TABLE_6_2_NOISE", "table_6_2", "table_6_2_mission"]

#: Sensor noise [°C per sensor] of the thesis's final scheme (§6.8 adds noise without
#: giving σ): 0.004 °C, the accuracy class of a CTD thermistor (SBE 19plus: 0.005 °C),
#: chosen without looking at the energies.  With it this curve gives 4106 / 4896 / 25540 J
#: (+2 / −16 / −15 %); only σ in 0.0042–0.0048 °C would put all three within 15 %.
TABLE_6_2_NOISE = 0.004


def table_6_2_mission(
    period: float,
    noise: float = TABLE_6_2_NOISE,
    *,
    rng: int = 0,
    dt: float = 1e-3,
    record_dt: float = 1.0,
) -> ReplayResult:
    """One mission of table 6.2: 2500 s on the eq. 6.2 parabola, table 6.3, ω = 2π/T.

    Parameters
    ----------
    period : float
        Perturbation period T [s].
    noise : float, default TABLE_6_2_NOISE (0.004 °C)
        Sensor noise σ [°C per sensor].
    rng : int, default 0
        Seed of the noise.
    dt : float, default 1e-3
        Simulation step [s] (the thesis's).
    record_dt : float, default 1.0
        Time step of the recorded series [s] (energy and crossings are counted at
        every simulation step whatever it is).

    Returns
    -------
    ReplayResult

    Examples
    --------
    >>> r = table_6_2_mission(30.0, dt=1e-2)
    >>> r.metrics.crossings
    131
    """
    cfg = ESCConfig(omega=2 * np.pi / period, noise=float(noise), dt=dt)
    return replay("thesis-parabola", cfg, duration=2500.0, record_dt=record_dt, rng=rng)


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
        r = table_6_2_mission(period, noise, rng=rng, dt=dt)
        rows.append(
            {
                "T_s": float(period),
                "omega": float(r.config.omega),
                "energy_J": r.metrics.energy_J,
                "crossings": r.metrics.crossings,
            }
        )
    return rows
