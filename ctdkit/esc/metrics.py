"""Metrics block: how well a replay tracked the maximum gradient (numpy only)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ctdkit._typing import ArrayLike
from ctdkit._validation import as_float_array

__all__ = [
    "CONVERGENCE_TOLERANCE",
    "LOCK_TIME",
    "ESCMetrics",
    "compute_metrics",
    "first_lock",
    "fraction_within",
]

#: abs(Ẑ_MAF − z_true) that counts as converged [m].
CONVERGENCE_TOLERANCE = 0.5
#: A tracker has *locked* once its estimate stayed within 1 m of the true
#: max-gradient depth for this long [s] (one thesis perturbation period).
LOCK_TIME = 30.0


@dataclass(frozen=True)
class ESCMetrics:
    """Summary of a replay (the keys of ``ctdkit replay --json``).

    Attributes
    ----------
    z_hat_final, z_hat_maf_final : float
        Ẑ and Ẑ_MAF at the end [m].
    gradient_final : float
        Measured gradient y averaged over the last perturbation period [°C/m].
    z_true, max_gradient_true : float
        Depth [m] and value [°C/m] of the field's maximum gradient at the end.
    t_converge_s : float or None
        First time after which abs(Ẑ_MAF − z_true(t)) ≤ 0.5 m holds to the end [s];
        None if never.
    steady_state_error_m : float
        Mean abs(Ẑ_MAF − z_true) over the last 200 s (or last fifth of the run) [m].
    rms_error_m : float
        RMS of Ẑ_MAF − z_true(t) over the ESC phase [m].
    crossings : int
        Number of times the vehicle depth crossed the max-gradient depth.
    energy_J : float
        Thruster energy ∫P dt over the whole run [J].
    duration_s : float
        Simulated time [s].
    """

    z_hat_final: float
    z_hat_maf_final: float
    gradient_final: float
    z_true: float
    max_gradient_true: float
    t_converge_s: float | None
    steady_state_error_m: float
    rms_error_m: float
    crossings: int
    energy_J: float  # noqa: N815 - the JSON key
    duration_s: float

    def to_dict(self) -> dict[str, object]:
        """The metrics as a dict with the JSON key names."""
        return asdict(self)


def compute_metrics(
    time: ArrayLike,
    z_hat: ArrayLike,
    z_hat_maf: ArrayLike,
    y: ArrayLike,
    z_true: ArrayLike,
    g_true: ArrayLike,
    esc: ArrayLike,
    *,
    period: float,
    crossings: int,
    energy: float,
    duration: float,
) -> ESCMetrics:
    """Compute :class:`ESCMetrics` from a (decimated) replay series.

    ``esc`` is a boolean mask of the samples in the ESC phase; ``z_true`` and
    ``g_true`` the truth at each sample.

    Examples
    --------
    >>> t = np.arange(0.0, 100.0, 1.0)
    >>> zm = 15 + 10 * np.exp(-t / 10)
    >>> m = compute_metrics(t, zm, zm, 0.2 + 0 * t, 15 + 0 * t, 0.225 + 0 * t, t >= 0,
    ...                     period=30, crossings=0, energy=0.0, duration=100.0)
    >>> m.t_converge_s, round(m.gradient_final, 3)
    (30.0, 0.2)
    """
    t = as_float_array(time, "time", ndim=1, min_size=1)
    zh, zm, yy = (
        as_float_array(a, n) for a, n in ((z_hat, "z_hat"), (z_hat_maf, "z_hat_maf"), (y, "y"))
    )
    zt, gt = as_float_array(z_true, "z_true"), as_float_array(g_true, "g_true")
    mask = np.asarray(esc, dtype=bool)
    err = np.abs(zm - zt)
    if mask.any():
        idx = np.flatnonzero(mask)
        bad = idx[err[idx] > CONVERGENCE_TOLERANCE]
        if bad.size == 0:
            t_conv: float | None = float(t[idx[0]])
        elif bad[-1] == idx[-1]:
            t_conv = None
        else:
            t_conv = float(t[idx[idx > bad[-1]][0]])
        rms = float(np.sqrt(np.mean((zm[mask] - zt[mask]) ** 2)))
    else:
        t_conv, rms = None, float("nan")
    window = min(200.0, duration / 5.0)
    last = mask & (t >= t[-1] - window)
    sse = float(np.mean(err[last])) if last.any() else float("nan")
    per = t >= t[-1] - period
    return ESCMetrics(
        z_hat_final=float(zh[-1]),
        z_hat_maf_final=float(zm[-1]),
        gradient_final=float(np.mean(yy[per])),
        z_true=float(zt[-1]),
        max_gradient_true=float(gt[-1]),
        t_converge_s=t_conv,
        steady_state_error_m=sse,
        rms_error_m=rms,
        crossings=int(crossings),
        energy_J=float(energy),
        duration_s=float(duration),
    )


def first_lock(
    time: np.ndarray, estimate: np.ndarray, z_true: np.ndarray, hold: float = LOCK_TIME
) -> float | None:
    """Start of the first stretch of ``hold`` [s] with abs(estimate − z_true) ≤ 1 m (None: never).

    Examples
    --------
    >>> t = np.arange(0.0, 100.0)
    >>> first_lock(t, np.where(t < 20, 5.0, 0.5), np.zeros_like(t))
    20.0
    """
    ok = np.abs(np.asarray(estimate) - np.asarray(z_true)) <= 1.0
    ok &= np.isfinite(estimate)
    if not ok.any():
        return None
    d = np.diff(np.concatenate([[0], ok.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    long = (time[ends] - time[starts] >= hold) | (ends == time.size - 1) & (
        time[-1] - time[starts] >= min(hold, 0.5 * (time[-1] - time[0]))
    )
    return float(time[starts[long][0]]) if long.any() else None


def fraction_within(
    time: np.ndarray,
    z: np.ndarray,
    z_true: np.ndarray,
    since: float | None,
    tolerance: float = 1.0,
    where: np.ndarray | None = None,
) -> float | None:
    """Fraction of the samples from ``since`` [s] on with abs(z − z_true) ≤ ``tolerance`` [m].

    None when ``since`` is None (never locked) or no sample counts; ``where``
    (boolean, one per sample) keeps only some samples (e.g. the time with a
    well-defined truth, :func:`ctdkit.esc.recorded.truth_flags`).

    Examples
    --------
    >>> t = np.arange(10.0)
    >>> fraction_within(t, np.r_[[5.0] * 5, [0.2] * 5], np.zeros(10), 4.0)
    0.8333333333333334
    >>> fraction_within(t, np.r_[[5.0] * 5, [0.2] * 5], np.zeros(10), 4.0, where=t != 4)
    1.0
    """
    if since is None:
        return None
    keep = np.asarray(time) >= since
    if where is not None:
        keep &= np.asarray(where, dtype=bool)
    if not keep.any():
        return None
    return float(np.mean(np.abs(np.asarray(z)[keep] - np.asarray(z_true)[keep]) <= tolerance))
