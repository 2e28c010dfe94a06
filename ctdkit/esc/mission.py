"""Mission block (thesis fig. 3.5): reference depth programmes around the ESC (numpy only).

* ``esc``: track by ESC from the start depth.
* ``profiles-then-esc``: four full vertical profiles between ``z_top`` and
  ``z_bottom`` (down, up, down, up, at ``profile_speed``), then ESC from where
  the vehicle is.
* ``profiles-surface-esc``: the four profiles end at the surface; the vehicle
  then goes to a first reference — the user's start depth, or the depth where
  the gradient first reaches ``start_fraction`` (40 %) of the maximum measured
  in the four profiles — and starts ESC there.

If ``mission_time`` ends while the ESC has no track (Ẑ_MAF moved more than
``track_tolerance`` over the last three periods) the vehicle returns to the
surface (``z_top``) for the rest of the replay.
"""

from __future__ import annotations

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array

__all__ = [
    "PLATEAU",
    "STATE_CODES",
    "first_reference",
    "has_track",
    "profile_reference",
    "transit_reference",
]

#: Values of the ``state`` variable of a replay.
STATE_CODES = {"profiling": 0, "transit": 1, "esc": 2, "surfacing": 3}
#: Hold at each turn of a profile / end of a transit [s].
HOLD = 5.0
#: Bins within this fraction of the largest measured gradient form its plateau
#: (:func:`first_reference`, :func:`ctdkit.esc.recorded.plateau`).
PLATEAU = 0.02


def transit_reference(z_from: float, z_to: float, speed: float, dt: float) -> FloatArray:
    """Reference ramp from ``z_from`` to ``z_to`` at ``speed`` [m/s], then a 5 s hold.

    Examples
    --------
    >>> r = transit_reference(0.0, 1.0, 0.5, 0.5)
    >>> r[:4].tolist(), r.size
    ([0.25, 0.5, 0.75, 1.0], 14)
    """
    n = max(1, int(np.ceil(abs(z_to - z_from) / (speed * dt))))
    ramp = z_from + (z_to - z_from) * np.arange(1, n + 1) / n
    return np.concatenate([ramp, np.full(int(round(HOLD / dt)), z_to)])


def profile_reference(
    z_start: float, z_top: float, z_bottom: float, speed: float, dt: float, n: int = 4
) -> FloatArray:
    """Reference of ``n`` full profiles (down, up, …) from ``z_start`` [m]."""
    legs, here = [], z_start
    for i in range(n):
        target = z_bottom if i % 2 == 0 else z_top
        legs.append(transit_reference(here, target, speed, dt))
        here = target
    return np.concatenate(legs)


def first_reference(
    depth: ArrayLike, gradient: ArrayLike, fraction: float = 0.4, plateau: float = PLATEAU
) -> float:
    """Shallowest depth where the gradient reaches ``fraction`` of its maximum [m].

    The measured gradients of the profiles are averaged in 0.5 m depth bins
    first.  With ``fraction = 1`` (the depth of the largest gradient, the
    recorded-data default) the reference is the middle of the run of
    contiguous bins within ``plateau`` (2 %) of the maximum around the bin
    of the maximum: between two levels of a sparse cast (an Argo float's
    10 dbar) the interpolated gradient is flat, and its first bin is an edge
    of the layer, not its centre (the rule of a 1 m-binned maximum).

    Examples
    --------
    >>> z = np.linspace(0, 30, 301)
    >>> round(first_reference(z, np.exp(-((z - 15) / 3) ** 2)), 2)
    12.25
    >>> flat = np.interp(z, [0, 10, 20, 30], [0.1, 0.5, 0.5, 0.2])   # levels 10 m apart
    >>> round(first_reference(z, flat, 1.0), 2)
    15.25
    """
    z = as_float_array(depth, "depth", ndim=1, min_size=2)
    g = as_float_array(gradient, "gradient", ndim=1)
    ok = np.isfinite(z) & np.isfinite(g)
    edges = np.arange(np.floor(z[ok].min()), z[ok].max() + 0.5, 0.5)
    k = np.clip(np.digitize(z[ok], edges) - 1, 0, edges.size - 1)
    sums = np.bincount(k, g[ok], minlength=edges.size)
    counts = np.bincount(k, minlength=edges.size)
    with np.errstate(invalid="ignore"):
        mean = sums / counts
    valid = counts > 0
    top = np.nanmax(mean[valid])
    if not top > 0:
        raise ValueError(f"the profiles show no positive gradient (maximum {top:.3g} °C/m)")
    first = int(np.flatnonzero(valid & (mean >= fraction * top))[0])
    if fraction < 1:
        return float(edges[first] + 0.25)
    near = valid & (mean >= (1 - plateau) * top)
    last = first
    while first > 0 and near[first - 1]:
        first -= 1
    while last + 1 < edges.size and near[last + 1]:
        last += 1
    return float((edges[first] + edges[last]) / 2 + 0.25)


def has_track(time: ArrayLike, z_hat_maf: ArrayLike, window: float, tolerance: float) -> bool:
    """True when Ẑ_MAF moved by at most ``tolerance`` [m] over the last ``window`` [s]."""
    t = as_float_array(time, "time", ndim=1)
    z = as_float_array(z_hat_maf, "z_hat_maf", ndim=1)
    if t.size == 0 or t[-1] - t[0] < window:
        return False
    last = z[t >= t[-1] - window]
    return bool(np.ptp(last) <= tolerance)
