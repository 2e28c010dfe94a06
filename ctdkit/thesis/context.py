"""What the chapter steps share: the run context (data, seed, replay cache) and small helpers."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ctdkit.esc.energy_table import TABLE_6_2_NOISE
from ctdkit.thesis.model import Line, Panel

__all__ = [
    "THESIS_NOISE",
    "Context",
    "base_config",
    "gradient_time",
    "period_mean",
    "settle_time",
    "faster",
    "final_scheme",
    "gradient_panel",
    "ratio",
    "t_converge",
    "times",
    "zhat_panel",
]


#: Sensor noise σ of the final scheme (§6.8) [°C per sensor]: the thesis adds noise but
#: does not print σ; 0.004 °C is of the order of a CTD thermistor's initial accuracy
#: (SBE 19plus: 0.005 °C).  It is not fitted to any published number.  One value with
#: :data:`ctdkit.esc.energy_table.TABLE_6_2_NOISE`.
THESIS_NOISE = TABLE_6_2_NOISE


class Context:
    """Shared inputs of the steps: data folder, seed, and a cache of replays."""

    def __init__(self, data: Path | None, seed: int, realisations: int) -> None:
        self.data, self.seed, self.realisations = data, seed, realisations
        self._replays: dict[Any, Any] = {}

    def replay(self, source: Any, config: Any, **kw: Any) -> Any:
        """A replay of ``source``; built-in profiles are cached by (name, config, options)."""
        from ctdkit.esc import replay

        if not isinstance(source, str):  # recorded casts: not cached
            return replay(source, config, **kw)
        key = (source, config, tuple(sorted(kw.items())))
        if key not in self._replays:
            self._replays[key] = replay(source, config, **kw)
        return self._replays[key]

    def cast(self, relpath: str, leg: str | None = None) -> Any:
        """A real cast of the data folder (one leg), or None without data."""
        import warnings

        import ctdkit

        if self.data is None:
            return None
        path = self.data / relpath
        if not path.exists():
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ctdkit.CtdkitWarning)
            ds = ctdkit.read(path)
        if leg not in (None, "up", "down"):
            raise ValueError(f"leg must be 'up', 'down' or None; found {leg!r}")
        return ds if leg is None else ctdkit.select_leg(ds, "up" if leg == "up" else "down")


def base_config(**changes: Any) -> Any:
    """Table 6.3 at Δt = 10 ms, with ``changes``."""
    from ctdkit.esc import ESCConfig

    return ESCConfig(dt=0.01).replace(**changes)


def times(r: Any) -> np.ndarray:
    """Time axis of a replay [s]."""
    return r.series["time"].values


def t_converge(r: Any) -> float | None:
    """Convergence time of a replay [s]; None if it never converged."""
    return r.metrics.t_converge_s


def ratio(slow: float | None, fast: float | None) -> float | None:
    """``slow / fast`` (None without both or for a zero ``fast``)."""
    return None if slow is None or fast is None or fast == 0 else slow / fast


def faster(a: float | None, b: float | None) -> bool:
    """Run with convergence time ``a`` converges faster than ``b`` (None = never)."""
    return a is not None and (b is None or a < b)


def zhat_panel(runs: Sequence[tuple[str, Any]], title: str, var: str = "z_hat") -> Panel:
    """Ẑ (or ``var``) of each run against time, with the max-gradient depth."""
    lines = [Line(times(r), r.series[var].values, label) for label, r in runs]
    r0 = runs[0][1]
    lines.append(Line(times(r0), r0.series["z_true"].values, "max-gradient depth", "k--", 1.0))
    name = {"z_hat": "Ẑ", "z_hat_maf": "Ẑ_MAF"}.get(var, var)
    return Panel(tuple(lines), "time [s]", f"{name} [m]", title, invert_y=True)


def gradient_panel(items: Sequence[tuple[str, Any]], title: str) -> Panel:
    """Gradient profiles (``GradientResult`` objects) against depth, depth down."""
    lines = tuple(Line(g.gradient, g.depth, label, "-", 0.8) for label, g in items)
    return Panel(lines, "−dT/dz [°C/m]", "depth [m]", title, invert_y=True)


def settle_time(t: Any, error: Any, tolerance: float) -> float | None:
    """First time after which ``abs(error) <= tolerance`` holds to the end [s]; None if never.

    Examples
    --------
    >>> settle_time([0, 1, 2, 3], [2.0, 0.7, 0.3, 0.1], 0.5)
    2.0
    """
    t, e = np.asarray(t, dtype=float), np.abs(np.asarray(error, dtype=float))
    bad = np.flatnonzero(~(e <= tolerance))
    if bad.size == 0:
        return float(t[0])
    return None if bad[-1] == t.size - 1 else float(t[bad[-1] + 1])


def period_mean(r: Any, var: str = "y") -> np.ndarray:
    """Trailing mean of a replay series over one perturbation period (NaN before one period)."""
    t, x = times(r), r.series[var].values
    n = max(1, int(round(r.config.period / float(t[1] - t[0]))))
    out = np.full(x.size, np.nan)
    out[n - 1 :] = np.convolve(x, np.ones(n) / n, mode="valid")
    return out


def gradient_time(r: Any, fraction: float = 0.95) -> float | None:
    """First time after which the period-mean gradient stays ≥ ``fraction`` of the true peak [s]."""
    pm = period_mean(r)
    short = fraction * r.series["max_gradient_true"].values - pm
    return settle_time(times(r), np.where(np.isnan(short), np.inf, np.maximum(short, 0.0)), 0.0)


def final_scheme(ctx: Context) -> Any:
    """The final scheme of §6.8 (fig. 6.31, fig. 7.2): table 6.3, sensor noise, Δt = 1 ms."""
    from ctdkit.esc import ESCConfig

    cfg = ESCConfig(noise=THESIS_NOISE)
    return ctx.replay("thesis-parabola", cfg, duration=2500.0, rng=ctx.seed)
