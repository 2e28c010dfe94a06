r"""Defaults for replays on recorded data, the maxima a tracker can hold, and why it did not settle.

The thesis's table 6.3 is tuned on smooth synthetic profiles (ch. 6).  On
recorded casts (thesis §7.3, the MARES AUV casts) it changes three settings,
so that noise and fine structure do not trap the ESC in a local maximum:
A1 = 0.1, A2 = 1.25 m, K_ζ = 3 (:data:`REAL_DATA`), and it starts the ESC near
the thermocline instead of at the surface.  :func:`recorded_config` applies
those settings with a profile-first mission (fig. 3.5,
``profiles-surface-esc``) whose first ESC reference is the depth of the
largest gradient the vehicle measured in its four profiles
(``start_fraction = 1``), and mission limits from the data's useful range
(:func:`useful_range`), so that a 2000 m Argo cast does not send the profiler
through 2000 m of quiet water.

:func:`maxima` names the largest maximum of the gradient within the mission
limits (``z_true_global``) and the local maximum nearest to where the tracker
ended (``z_true_local``); :func:`convergence_note` says in one line why an
estimate never settled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ctdkit._typing import FloatArray
from ctdkit.esc.config import ESCConfig
from ctdkit.esc.environment import Field
from ctdkit.esc.mission import PLATEAU, STATE_CODES

__all__ = [
    "DEPTH_MARGIN",
    "REAL_DATA",
    "SIGNIFICANT_FRACTION",
    "SURFACE_LAYER",
    "MAX_SPAN",
    "MAX_GRADIENT",
    "AMBIGUITY",
    "NO_GRADIENT",
    "NEAR_EQUAL",
    "TruthFlags",
    "convergence_note",
    "default_time_scale",
    "FLAT",
    "flat_maximum",
    "maxima",
    "plateau",
    "recorded_config",
    "recorded_duration",
    "second_maximum",
    "sensor_gradient_profile",
    "truth_flags",
    "useful_range",
]

#: The thesis's settings for recorded data (§7.3: "A1 = 0.1, A2 = 1.25, K_ζ = 3").
REAL_DATA: dict[str, float] = {"a1": 0.1, "a2": 1.25, "k_zeta": 3.0}
#: A gradient counts as significant above this fraction of the largest one (:func:`useful_range`).
SIGNIFICANT_FRACTION = 0.2
#: Depth kept below the deepest significant gradient [m] (:func:`useful_range`).
DEPTH_MARGIN = 10.0
#: Shallowest default upper limit on recorded data [m]: real casts carry
#: surface-soak and wave artefacts in their top metres (the MANIFEST of the
#: test data drops the top 3 m for the same reason).
SURFACE_LAYER = 3.0
#: Shallowest default lower limit [m] (table 6.3's z_bottom).
MIN_BOTTOM = 30.0
#: Time left for the ESC after the four profiles [s] (:func:`recorded_duration`).
ESC_TIME = 1500.0
#: Largest gradient [°C/m] below which the water counts as unstratified (nothing to track).
NO_GRADIENT = 1e-4
#: Largest gradient [°C/m] a thermocline shows at the sensors' 1 m baseline: sharper
#: is a failed sensor or a spike (the strongest in the test data is Sparkling Lake's
#: ≈ 5 °C/m metalimnion; ocean thermoclines stay below ≈ 2 °C/m).
MAX_GRADIENT = 20.0
#: Two maxima of the gradient more than 1 m apart and within this fraction of
#: each other make the true max-gradient depth ambiguous (:func:`truth_flags`).
AMBIGUITY = 0.1
#: A second maximum of the measured gradient, more than 1 m from the global one,
#: reaching this fraction of it makes "the" max-gradient depth a matter of scale
#: (:func:`second_maximum`): SBE19plus's two steps, 0.77 and 0.91 °C/m to the
#: sensors, swap order in 1 m bins shifted by 0.25 m.
NEAR_EQUAL = 0.8
#: Longest default replay of a recorded T(z, t) [s]: longer records (a lake chain over
#: months) are replayed faster than recorded (:func:`default_time_scale`).
MAX_SPAN = 86400.0


def sensor_gradient_profile(
    field: Field, dist: float, t: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """What two sensors ∓``dist`` about the CM measure at each depth of the field's grid.

    Returns the depths [m] and y(z) = −(T(z + dist) − T(z − dist))/(2 dist) [°C/m]
    at time ``t`` [s] (the static map the ESC climbs).

    Examples
    --------
    >>> from ctdkit.esc import field_from_function
    >>> f = field_from_function(lambda z: 20 - 0.1 * z, (0, 10))
    >>> z, y = sensor_gradient_profile(f, 0.5)
    >>> round(float(y[500]), 6)
    0.1
    """
    z = field.depth
    y = -(field(z + dist, t) - field(z - dist, t)) / (2.0 * dist)
    return z, np.asarray(y, dtype=float)


def useful_range(field: Field, dist: float = 0.5, z_top: float = 0.675) -> tuple[float, float]:
    """Mission limits [m] from the data: the surface limit and the data's useful depth.

    The lower limit is the deepest depth where the measured gradient (two
    sensors ∓``dist``, at any time of the field) still reaches
    :data:`SIGNIFICANT_FRACTION` (20 %) of its largest value below ``z_top``, plus
    :data:`DEPTH_MARGIN` (10 m), at least :data:`MIN_BOTTOM` (30 m, table 6.3)
    and never deeper than the deepest record minus ``dist`` (so the lower
    sensor stays in the data).  The upper limit is ``z_top``, moved down to
    the shallowest record + ``dist`` when the data start deeper
    (:func:`recorded_config` passes at least :data:`SURFACE_LAYER`, 3 m).

    Examples
    --------
    >>> from ctdkit.esc import field_from_cast
    >>> z = np.arange(0.0, 2000.0, 2.0)
    >>> f = field_from_cast(z, 4 + 16 / (1 + np.exp((z - 40) / 3)))   # Argo-like: 2000 m
    >>> useful_range(f)
    (0.75, 58.25)
    >>> useful_range(f, z_top=3.0)
    (3.0, 58.25)
    """
    z = field.depth
    top = max(float(z_top), float(z[0]) + dist)
    deepest = float(z[-1]) - dist
    times = field.times if field.times.size <= 400 else field.times[:: field.times.size // 400]
    g = np.max([sensor_gradient_profile(field, dist, float(t))[1] for t in times], axis=0)
    below = z >= top
    if not below.any() or not np.nanmax(g[below]) > 0:
        return top, max(deepest, top + 1.0)
    sig = np.flatnonzero(below & (g >= SIGNIFICANT_FRACTION * np.nanmax(g[below])))
    bottom = max(float(z[sig[-1]]) + DEPTH_MARGIN, MIN_BOTTOM)
    return top, float(min(bottom, max(deepest, top + 1.0)))


def recorded_config(field: Field, config: ESCConfig | None = None, **changes: Any) -> ESCConfig:
    """Replay settings for a recorded field: §7.3 gains, profile-first start, data limits.

    ``config`` (default table 6.3) gets :data:`REAL_DATA`, ``start_fraction = 1``
    (the first ESC reference is the depth of the largest measured gradient)
    and the limits of :func:`useful_range` with ``z_top`` at least
    :data:`SURFACE_LAYER` (3 m); ``changes`` (e.g. the options a user gave on
    the command line) override any of them.

    Examples
    --------
    >>> from ctdkit.esc import field_from_cast
    >>> z = np.arange(0.0, 50.0, 0.5)
    >>> cfg = recorded_config(field_from_cast(z, 20 - 4 * np.tanh((z - 12) / 2)))
    >>> cfg.a1, cfg.a2, cfg.k_zeta, cfg.start_fraction, cfg.z_top, cfg.z_bottom
    (0.1, 1.25, 3.0, 1.0, 3.0, 30.0)
    """
    base = ESCConfig() if config is None else config
    dist = float(changes.get("dist", base.dist))
    top, bottom = useful_range(
        field, dist, float(changes.get("z_top", max(base.z_top, SURFACE_LAYER)))
    )
    settings: dict[str, Any] = {
        **REAL_DATA,
        "start_fraction": 1.0,
        "z_top": top,
        "z_bottom": bottom,
    }
    settings.update(changes)
    return base.replace(**settings)


def recorded_duration(config: ESCConfig) -> float:
    """Default time of a profile-first mission [s]: four profiles, the transit, 1500 s of ESC.

    The transit to the first ESC reference is counted at its longest (the
    whole range); at least 2500 s.

    Examples
    --------
    >>> recorded_duration(ESCConfig(z_bottom=100.0))
    3486.5
    """
    legs = 5 * (config.z_bottom - config.z_top) / config.profile_speed
    return float(round(max(2500.0, legs + ESC_TIME), 1))


def default_time_scale(field: Field) -> float:
    """How much faster than recorded a T(z, t) is replayed by default: its span / 1 day, at least 1.

    A glider log of hours replays in real time; a thermistor chain of 200 days
    replays 200 times faster (each day in 432 s), so that the vehicle's 30 s
    dither meets the record's changes in a replay of one simulated day.

    Examples
    --------
    >>> from ctdkit.esc import field_from_profiles
    >>> z = [0.0, 1.0]
    >>> default_time_scale(field_from_profiles([0, 3600], z, [[20, 19], [21, 19]]))
    1.0
    >>> default_time_scale(field_from_profiles([0, 200 * 86400.0], z, [[20, 19], [21, 19]]))
    200.0
    """
    span = float(field.times[-1] - field.times[0])
    return max(1.0, span / MAX_SPAN)


def _local_maxima(z: FloatArray, y: FloatArray, floor: float) -> FloatArray:
    """Depths of the local maxima of ``y`` above ``floor`` (plateaus: their middle)."""
    keep = np.flatnonzero(y >= floor)
    peaks = []
    for run in np.split(keep, np.flatnonzero(np.diff(keep) > 1) + 1):
        if run.size == 0:
            continue
        seg = y[run]
        inner = (seg[1:-1] >= seg[:-2]) & (seg[1:-1] >= seg[2:])
        cand = list(run[1:-1][inner]) + [run[int(np.argmax(seg))]]
        peaks += [int(c) for c in cand]
    if not peaks:
        return np.zeros(0)
    idx = np.unique(peaks)
    # merge plateaus / neighbours within one sensor baseline into their best point
    out = [idx[0]]
    for i in idx[1:]:
        if z[i] - z[out[-1]] <= 1.0:
            if y[i] > y[out[-1]]:
                out[-1] = i
        else:
            out.append(i)
    return z[np.asarray(out)]


def plateau(z: FloatArray, y: FloatArray, fraction: float = PLATEAU) -> tuple[float, float]:
    """Top and bottom [m] of the layer where ``y`` stays within ``fraction`` of its maximum.

    Between two levels of a sparse cast (Argo at 10 dbar, a glider's thinned
    log) the interpolated temperature is linear, so the gradient is flat over
    the whole gap and its maximum is the layer, not a depth; its middle is
    the convention of a 1 m-binned maximum.

    Examples
    --------
    >>> z = np.arange(0.0, 40.0, 0.5)
    >>> plateau(z, np.interp(z, [0, 19, 28, 40], [0.1, 0.55, 0.55, 0.2]))
    (19.0, 28.0)
    """
    k = int(np.argmax(y))
    near = y >= (1 - fraction) * y[k] if y[k] > 0 else y >= y[k]
    a = b = k
    while a > 0 and near[a - 1]:
        a -= 1
    while b + 1 < y.size and near[b + 1]:
        b += 1
    return float(z[a]), float(z[b])


def maxima(
    field: Field, config: ESCConfig, z_end: float, t: float = 0.0
) -> tuple[float, float, float, float]:
    """The global maximum and the local maximum nearest to ``z_end`` of the measured gradient.

    The gradient is what the two sensors measure (:func:`sensor_gradient_profile`)
    at time ``t``, within ``[z_top, z_bottom]``; the global one is the middle
    of its :func:`plateau` (a sparse cast's flat gradient between two
    levels); local maxima are those above a third of it, merged within 1 m.

    Returns
    -------
    tuple of float
        ``(z_global, y_global, z_local, y_local)`` [m, °C/m, m, °C/m];
        ``z_local == z_global`` when the tracker holds the global maximum.

    Examples
    --------
    >>> from ctdkit.esc import field_from_function
    >>> two = lambda z: 20 - 1.0 * np.tanh((z - 6) / 1) - 2.0 * np.tanh((z - 14) / 1)
    >>> f = field_from_function(two, (0, 30))
    >>> [round(v, 1) for v in maxima(f, ESCConfig(), 6.3)]
    [14.0, 1.8, 6.0, 0.9]
    """
    z, y = sensor_gradient_profile(field, config.dist, t)
    inside = (z >= config.z_top) & (z <= config.z_bottom)
    z, y = z[inside], y[inside]
    if z.size == 0:
        return (math.nan,) * 4
    top, bottom = plateau(z, y)
    z_g, y_g = (top + bottom) / 2, float(np.max(y))
    peaks = _local_maxima(z, y, y_g / 3.0) if y_g > 0 else np.zeros(0)
    if peaks.size == 0 or not math.isfinite(z_end):
        return z_g, y_g, z_g, y_g
    z_l = float(peaks[np.argmin(np.abs(peaks - z_end))])
    if top - 1.0 <= z_l <= bottom + 1.0:  # on the global maximum (or its flat layer)
        z_l = z_g
    return z_g, y_g, z_l, float(np.interp(z_l, z, y))


#: Relative tolerance [-] within which the largest measured gradient counts as *flat*
#: (:func:`flat_maximum`): a sparse cast's linear segment is constant to rounding,
#: while a smooth peak (the thesis parabola: within 2 % of its top over ±2.1 m)
#: stays within 0.1 % only over ±0.47 m, narrower than the dither.
FLAT = 0.001


def flat_maximum(field: Field, config: ESCConfig, t: float = 0.0) -> tuple[float, float] | None:
    """The layer [m] over which the largest measured gradient is flat, when wider than 2 A2.

    Within it (the linear segment between two levels of a sparse cast) the
    dithered sensors measure the same gradient everywhere: the ESC has nothing
    to climb and the data do not place the maximum better than the layer.
    Same gradient and limits as :func:`maxima`; flat means within :data:`FLAT`
    of the largest value (a smooth peak has a top to climb); None for a layer
    narrower than the dither's peak-to-peak excursion 2 A2.

    Examples
    --------
    >>> from ctdkit.esc import field_from_cast
    >>> z = np.arange(0.25, 60.0, 0.5)
    >>> f = field_from_cast(z, np.interp(z, [0, 10, 20, 30, 40], [20, 19, 16, 11, 9]))
    >>> flat_maximum(f, ESCConfig())
    (20.75, 29.25)
    """
    z, y = sensor_gradient_profile(field, config.dist, t)
    inside = (z >= config.z_top) & (z <= config.z_bottom)
    if not inside.any() or not np.max(y[inside]) > 0:
        return None
    top, bottom = plateau(z[inside], y[inside], FLAT)
    return (top, bottom) if bottom - top > 2 * config.a2 else None


def second_maximum(field: Field, config: ESCConfig, t: float = 0.0) -> tuple[float, float]:
    """The largest local maximum of the measured gradient more than 1 m from the global one.

    "From the global one" counts from its flat layer (:func:`plateau`) when it
    has one.

    Same gradient and limits as :func:`maxima`; local maxima above a third of
    the global one, merged within 1 m.

    Returns
    -------
    tuple of float
        ``(z_second, fraction)``: its depth [m] and its gradient over the
        global one [1]; ``(nan, nan)`` when there is none.

    Examples
    --------
    >>> from ctdkit.esc import field_from_function
    >>> two = lambda z: 20 - 0.9 * np.tanh((z - 6) / 1) - 1.0 * np.tanh((z - 14) / 1)
    >>> [round(v, 2) for v in second_maximum(field_from_function(two, (0, 30)), ESCConfig())]
    [6.0, 0.9]
    """
    z, y = sensor_gradient_profile(field, config.dist, t)
    inside = (z >= config.z_top) & (z <= config.z_bottom)
    z, y = z[inside], y[inside]
    if z.size == 0 or not np.max(y) > 0:
        return math.nan, math.nan
    z_g, y_g, _, _ = maxima(field, config, math.nan, t)
    top, bottom = plateau(z, y)
    peaks = _local_maxima(z, y, y_g / 3.0)
    peaks = peaks[(peaks < top - 1.0) | (peaks > bottom + 1.0)]
    if peaks.size == 0:
        return math.nan, math.nan
    values = np.interp(peaks, z, y)
    k = int(np.argmax(values))
    return float(peaks[k]), float(values[k] / y_g)


def convergence_note(result: Any) -> str | None:
    """One line saying why a replay's estimate never settled (None when it converged).

    Checks, in order: no measurable gradient anywhere within the limits; a
    gradient sharper than :data:`MAX_GRADIENT` (a failed sensor: said even when
    the estimate settled on it, and ``converged`` is then False); no
    thermocline (an inversion stronger than any −dT/dz, :func:`truth_flags`); a
    gradient below the sensor noise; no gradient where the ESC started; a
    flat maximum wider than 2 A2 holding the estimate (:func:`flat_maximum`:
    sparse levels, a diffuse thermocline); the estimate pinned at a limit;
    still moving over the last three periods; settled by two near-equal
    maxima (:func:`second_maximum` from :data:`NEAR_EQUAL` on); on a local
    maximum; or settled away from the true maximum.
    """
    m, cfg, s = result.metrics, result.config, result.series
    z, y = sensor_gradient_profile(result.field, cfg.dist, float(s["time"].values[-1]))
    inside = (z >= cfg.z_top) & (z <= cfg.z_bottom)
    g_max = float(np.max(y[inside])) if inside.any() else 0.0
    if not g_max > NO_GRADIENT:
        return (
            f"no temperature gradient between z_top {cfg.z_top:g} m and z_bottom {cfg.z_bottom:g} m"
        )
    if g_max > MAX_GRADIENT:
        z_f = float(z[inside][np.argmax(y[inside])])
        return (
            f"the largest gradient {g_max:.3g} °C/m at {z_f:.2f} m is sharper than any "
            f"thermocline (> {MAX_GRADIENT:g} °C/m): a failed sensor or a spike; "
            "QC the cast first (ctdkit qc, ctdkit.prepare)"
        )
    if m.t_converge_s is not None:
        return None
    g_up = float(np.max(-y[inside]))
    if g_up > g_max:  # the rule of truth_flags: an inversion, no thermocline
        return (
            f"no thermocline to track: temperature increases with depth by up to "
            f"{g_up:.3g} °C/m, more than its largest decrease ({g_max:.3g} °C/m)"
        )
    noise = cfg.noise * math.sqrt(2.0) / (2.0 * cfg.dist)
    if noise > 0 and g_max < noise:
        return (
            f"the largest gradient {g_max:.3g} °C/m is below the sensor noise "
            f"({noise:.3g} °C/m for σ = {cfg.noise:g} °C)"
        )
    esc = s["state"].values == STATE_CODES["esc"]
    if esc.any():
        i0 = int(np.argmax(esc))
        z0 = float(s["z_hat"].values[i0])
        y0 = float(np.interp(z0, z, y))
        if abs(y0) < 0.01 * g_max and abs(float(s["z_hat_maf"].values[-1]) - z0) < 0.5:
            return (
                f"no gradient at the start depth {z0:.2f} m ({y0:.2g} °C/m; the maximum "
                f"{g_max:.3g} °C/m is at {m.z_true:.2f} m): start nearer, or use a "
                "profile-first mission"
            )
    zm = float(m.z_hat_maf_final)
    flat = flat_maximum(result.field, cfg, float(s["time"].values[-1]))
    top, bottom = flat if flat is not None else (math.nan, math.nan)
    if top - 0.5 <= zm <= bottom + 0.5:
        return (
            f"the largest gradient {g_max:.3g} °C/m is flat from {top:.2f} to {bottom:.2f} m "
            f"(sparse levels or a diffuse thermocline: the data do not place the maximum "
            f"within that layer); "
            f"Ẑ_MAF {zm:.2f} m is in it, {abs(zm - (top + bottom) / 2):.2f} m from its middle"
        )
    for name, lim in (("z_top", cfg.z_top), ("z_bottom", cfg.z_bottom)):
        if abs(zm - lim) < 0.05:
            return f"the estimate is pinned at {name} = {lim:g} m"
    t = s["time"].values
    last = s["z_hat_maf"].values[t >= t[-1] - 3 * cfg.period]
    if np.ptp(last) > cfg.track_tolerance:
        return (
            f"the estimate still moves ({np.ptp(last):.2f} m over the last three periods): "
            "run longer or raise K_zeta"
        )
    z_g, _, z_l, y_l = maxima(result.field, cfg, zm, float(t[-1]))
    z_2, f_2 = second_maximum(result.field, cfg, float(t[-1]))
    if f_2 >= NEAR_EQUAL and min(z_g, z_2) - 0.5 <= zm <= max(z_g, z_2) + 0.5:
        return (
            f"the estimate settled at {zm:.2f} m by two near-equal maxima, {z_g:.2f} m and "
            f"{z_2:.2f} m ({f_2:.0%} of the first): the data do not single out one step"
            + (
                f" (they are closer than the dither resolves, 2 A2 = {2 * cfg.a2:g} m)"
                if abs(z_g - z_2) < 2 * cfg.a2
                else ""
            )
        )
    if z_l != z_g and abs(zm - z_l) < 1.0:
        return (
            f"the estimate settled at {zm:.2f} m on a local maximum "
            f"({y_l:.3g} °C/m at {z_l:.2f} m); "
            f"the global one is at {z_g:.2f} m"
        )
    return (
        f"the estimate settled at {zm:.2f} m, {abs(zm - m.z_true):.2f} m from the true maximum "
        f"at {m.z_true:.2f} m (tolerance 0.5 m)"
    )


@dataclass(frozen=True)
class TruthFlags:
    """How well-defined the true max-gradient depth of a recorded field is, row by row.

    Attributes
    ----------
    times : numpy.ndarray
        Times of the field's rows [s].
    ambiguous : numpy.ndarray of bool
        A second maximum of the gradient, more than 1 m from the largest, reaches
        (1 − :data:`AMBIGUITY`) of it (a tracker on either peak is right).
    no_thermocline : numpy.ndarray of bool
        The column has no thermocline to track: its largest warming gradient
        (temperature *increasing* with depth, an inversion) exceeds its largest
        cooling gradient −dT/dz, or the largest −dT/dz is below
        :data:`NO_GRADIENT`.
    """

    times: FloatArray
    ambiguous: np.ndarray
    no_thermocline: np.ndarray

    def at(self, t: FloatArray) -> tuple[np.ndarray, np.ndarray]:
        """``(ambiguous, no_thermocline)`` at times ``t`` [s] (the row in force at each time)."""
        i = np.clip(np.searchsorted(self.times, np.asarray(t), "right") - 1, 0, self.times.size - 1)
        return self.ambiguous[i], self.no_thermocline[i]


def truth_flags(field: Field, config: ESCConfig, margin: float = AMBIGUITY) -> TruthFlags:
    """Flag the rows of ``field`` whose true max-gradient depth is ambiguous or meaningless.

    Within ``[z_top, z_bottom]`` of ``config``, on the gradient the truth is
    taken from (the centred difference of the field's table, 1 m across on its
    0.5 m grid): a row is *ambiguous* when :func:`maxima`'s local maxima above
    (1 − ``margin``) of the largest one (merged within 1 m) number two or more,
    and has *no thermocline* when its largest inversion (+dT/dz) exceeds its
    largest −dT/dz (a winter column warming into a halocline) or there is no
    gradient at all.  Used to report the fraction of time within 1 m over the
    time with a well-defined truth beside the raw fraction.

    Examples
    --------
    >>> from ctdkit.esc import field_from_profiles
    >>> z = np.arange(0.0, 30.0, 0.5)
    >>> one = 20 - 2 * np.tanh((z - 10) / 1.5)
    >>> two = one - 1.9 * np.tanh((z - 20) / 1.5)     # a second step, 5 % weaker
    >>> warm = 10 + 0.1 * z + 0.5 * np.tanh((z - 15) / 2)   # warming with depth
    >>> f = field_from_profiles([0, 1, 2], z, [one, two, warm], substeps=1)
    >>> q = truth_flags(f, ESCConfig())
    >>> q.ambiguous.tolist(), q.no_thermocline.tolist()
    ([False, True, True], [False, False, True])
    """
    z = field.depth
    inside = (z >= config.z_top) & (z <= config.z_bottom)
    g = -np.gradient(field.temperature, z, axis=-1)[:, inside]
    zi = z[inside]
    ambiguous = np.zeros(field.times.size, dtype=bool)
    for i, row in enumerate(g):
        top = float(np.max(row))
        ambiguous[i] = not top > NO_GRADIENT or _local_maxima(zi, row, (1 - margin) * top).size > 1
    down, up = np.max(g, axis=-1), np.max(-g, axis=-1)
    return TruthFlags(
        np.asarray(field.times, dtype=float), ambiguous, (up > down) | ~(down > NO_GRADIENT)
    )
