"""ESC configuration: the parameters of thesis table 6.3 (numpy only)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import numpy as np

__all__ = ["MISSIONS", "ESCConfig", "Mission"]

Mission = Literal["esc", "profiles-then-esc", "profiles-surface-esc"]
MISSIONS: tuple[str, ...] = ("esc", "profiles-then-esc", "profiles-surface-esc")


@dataclass(frozen=True)
class ESCConfig:
    r"""Parameters of the ESC loop, the vehicle and the mission (thesis table 6.3).

    Parameters
    ----------
    omega : float, default 0.21
        Frequency ω of both perturbation sine waves [rad/s] (T = 2π/ω ≈ 30 s).
        Higher ω → more phase lag through the vehicle → slower convergence and
        more energy; ω/3 → more oscillation (§6.4.1).
    phi : float, default 0.0
        Demodulation phase Φ [rad]; compensates the lag of vehicle + HPF
        (−5.59° + 5.52° ≈ 0, eq. 6.7–6.9).
    k_zeta : float, default 10.0
        Integrator gain K_ζ.  Convergence speed scales with A1·A2·K_ζ (§6.4.2).
    k_pid : float, default 5.0
        Position-controller multiplier: Kp = 5·K_PID (thesis final Kp = 25).
    a1 : float, default 0.5
        Amplitude A1 of the demodulation sine (a pure gain; trades one for one
        with K_ζ, fig. 6.18).
    a2 : float, default 1.0
        Amplitude A2 of the perturbation added to Ẑ: the vertical half-excursion
        of the vehicle [m] (A2 = 2 → 4 m travelled, §6.4.2).
    cm : float, default 0.675
        Centre of mass below the top of the vehicle [m]; the default ``z_top``
        is the CM depth with the top at the surface.
    dist : float, default 0.5
        Distance of each temperature sensor from the CM [m] (sensors 2·dist apart).
    z_top, z_bottom : float, default 0.675, 30.0
        Saturation limits of the depth reference (user safety limits) [m].
    dt : float, default 1e-3
        Simulation step Δt [s] (the thesis's Simulink step).
    omega_h : float, optional
        High-pass cut-off ω_h [rad/s]; default ω/10 (one decade below, §6.2).
    maf_feedback : bool, default False
        Feed Ẑ_MAF (instead of Ẑ) into the reference.
    noise : float, default 0.0
        Standard deviation σ of Gaussian noise added to each temperature sensor [°C].
    profile_speed : float, default 0.25
        Reference speed of the four mission profiles and of transits [m/s].
    mission_time : float, optional
        Mission time [s] after which the vehicle returns to the surface when the
        ESC has no track (fig. 3.5); default: the replay duration (never).
    track_tolerance : float, default 0.5
        A "track" exists when Ẑ_MAF varied by at most this much over the last
        three perturbation periods [m].
    start_fraction : float, default 0.4
        Fraction of the maximum gradient of the four profiles that sets the
        first reference of ``profiles-surface-esc`` (§3.2.4).
    n_sensors : int, default 2
        Number of temperature sensors, evenly spaced from −dist to +dist about
        the CM; more than two give the least-squares gradient (thesis ch. 5).
    thrusters : int, default 1
        Number of T100 thrusters sharing the vertical force equally in the
        energy model (each gives F/n; power n·P₁(F/n)).  The default 1 is the
        thesis's model (fig. 6.29: the whole controller force through one
        fitted T100 curve); with sensor noise σ ≈ 0.0045 °C it gives the three
        table 6.2 energies within 15 % (+10 / −12 / −14 %; noise-free −44 /
        −33 / −15 %); 4 counts the idle draw of all four thrusters (see
        :mod:`ctdkit.esc.energy`).

    Examples
    --------
    >>> cfg = ESCConfig()
    >>> cfg.kp, round(cfg.period, 2), cfg.cutoff
    (25.0, 29.92, 0.021)
    >>> cfg.replace(a1=0.1).a1
    0.1
    """

    omega: float = 0.21
    phi: float = 0.0
    k_zeta: float = 10.0
    k_pid: float = 5.0
    a1: float = 0.5
    a2: float = 1.0
    cm: float = 0.675
    dist: float = 0.5
    z_top: float = 0.675
    z_bottom: float = 30.0
    dt: float = 1e-3
    omega_h: float | None = None
    maf_feedback: bool = False
    noise: float = 0.0
    profile_speed: float = 0.25
    mission_time: float | None = None
    track_tolerance: float = 0.5
    start_fraction: float = 0.4
    thrusters: int = 1
    n_sensors: int = 2

    def __post_init__(self) -> None:
        for name in ("omega", "k_pid", "dt", "profile_speed", "track_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"ESCConfig.{name} must be finite and > 0; found {v!r}")
        for name in ("phi", "k_zeta", "a1", "a2", "cm", "dist", "z_top", "z_bottom", "noise"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v)):
                raise ValueError(f"ESCConfig.{name} must be a finite number; found {v!r}")
        if self.noise < 0 or self.dist <= 0 or self.a2 < 0:
            raise ValueError(
                f"ESCConfig needs noise >= 0, dist > 0 and a2 >= 0; found noise={self.noise}, "
                f"dist={self.dist}, a2={self.a2}"
            )
        if not self.z_bottom > self.z_top:
            raise ValueError(
                f"ESCConfig.z_bottom must be deeper than z_top; found z_top={self.z_top}, "
                f"z_bottom={self.z_bottom}"
            )
        if self.omega_h is not None and not (np.isfinite(self.omega_h) and self.omega_h > 0):
            raise ValueError(f"ESCConfig.omega_h must be > 0; found {self.omega_h!r}")
        if not (isinstance(self.thrusters, int) and 1 <= self.thrusters <= 4):
            raise ValueError(f"ESCConfig.thrusters must be 1, 2, 3 or 4; found {self.thrusters!r}")
        if not (isinstance(self.n_sensors, int) and self.n_sensors >= 2):
            raise ValueError(f"ESCConfig.n_sensors must be an int >= 2; found {self.n_sensors!r}")
        if not 0 < self.start_fraction <= 1:
            raise ValueError(
                f"ESCConfig.start_fraction must be in (0, 1]; found {self.start_fraction!r}"
            )

    @property
    def kp(self) -> float:
        """Proportional gain of the PD position controller Kp = 5·K_PID [N/m]."""
        return 5.0 * self.k_pid

    @property
    def period(self) -> float:
        """Perturbation period T = 2π/ω [s]."""
        return 2 * np.pi / self.omega

    @property
    def cutoff(self) -> float:
        """High-pass cut-off ω_h [rad/s] (ω/10 unless given)."""
        return self.omega / 10.0 if self.omega_h is None else float(self.omega_h)

    @property
    def maf_length(self) -> int:
        """Number of samples N = round(T/Δt) of the moving-average filter."""
        return max(1, round(self.period / self.dt))

    def sensor_weights(self) -> np.ndarray:
        """(offsets [m], least-squares weights [1/m]) of the sensors, shape (2, n_sensors).

        The measured gradient is ``y = −Σ wᵢ Tᵢ`` with ``wᵢ = oᵢ/Σo²``
        (for two sensors: −(T2 − T1)/(2·dist)).
        """
        from ctdkit.slopes import sensor_offsets, slope_weights

        o = sensor_offsets(self.n_sensors, 2 * self.dist) - self.dist
        return np.stack([o, slope_weights(o)])

    def replace(self, **changes: Any) -> ESCConfig:
        """A copy with ``changes`` applied (validated)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, object]:
        """The parameters as a dict."""
        return asdict(self)
