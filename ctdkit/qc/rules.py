"""Numpy kernels of raw-cast preparation and of the field's QC tests (vertical axis last).

Preparation of a raw cast (Sea-Bird SBE Data Processing, *Loop Edit* and
*Wild Edit*): :func:`in_air_array`, :func:`pressure_glitch_array`,
:func:`loop_edit_array`.  Argo real-time tests (Argo Quality Control Manual for
CTD and Trajectory Data, v3.x, §2.3): :func:`argo_pressure_increasing_array`,
:func:`argo_spike_array`, :func:`argo_gradient_array`,
:func:`argo_stuck_value_array`, :func:`argo_density_inversion_array`.  Tests of a
thermistor chain along time: :func:`chain_spike_array`,
:func:`chain_flat_line_array`, :func:`chain_row_array`.

Every test returns flags in the QARTOD scale (:data:`QARTOD_FLAGS`: 1 pass,
2 not evaluated, 3 suspect, 4 fail, 9 missing) or, for the preparation steps,
boolean masks; the xarray layer (:mod:`ctdkit.qc.prepare`,
:mod:`ctdkit.qc.qartod`, :mod:`ctdkit.qc.argo`, :mod:`ctdkit.qc.chain`) stores
them.  Nothing here drops a sample.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ctdkit._typing import ArrayLike
from ctdkit._validation import as_float_array, check_positive
from ctdkit.legs import find_legs

__all__ = [
    "FLAG_SCHEMES",
    "PREPARE_BAD",
    "PREPARE_BITS",
    "PREPARE_FLAG",
    "PASS",
    "NOT_EVALUATED",
    "SUSPECT",
    "FAIL",
    "MISSING",
    "QARTOD_FLAGS",
    "LoopEdit",
    "aggregate_flags",
    "argo_density_inversion_array",
    "argo_gradient_array",
    "argo_pressure_increasing_array",
    "argo_spike_array",
    "scheme_flag_name",
    "argo_stuck_value_array",
    "chain_flat_line_array",
    "chain_row_array",
    "chain_spike_array",
    "in_air_array",
    "loop_edit_array",
    "pressure_glitch_array",
    "qartod_flag_attrs",
]

PASS, NOT_EVALUATED, SUSPECT, FAIL, MISSING = 1, 2, 3, 4, 9
#: QARTOD flag scale (IOOS QARTOD manuals; ``ioos_qc.qartod.QartodFlags``).
QARTOD_FLAGS: dict[str, int] = {
    "pass": PASS,
    "not_evaluated": NOT_EVALUATED,
    "suspect": SUSPECT,
    "fail": FAIL,
    "missing": MISSING,
}


def qartod_flag_attrs(long_name: str) -> dict[str, object]:
    """CF attributes of a flag variable in the QARTOD scale (1, 2, 3, 4, 9).

    Examples
    --------
    >>> qartod_flag_attrs("spike test")["flag_meanings"]
    'pass not_evaluated suspect fail missing'
    """
    return {
        "long_name": long_name,
        "flag_values": np.array(list(QARTOD_FLAGS.values()), dtype=np.uint8),
        "flag_meanings": " ".join(QARTOD_FLAGS),
        "references": "IOOS QARTOD Manual for Real-Time Quality Control of In-situ "
        "Temperature and Salinity Data, v2.1 (2020)",
    }


def aggregate_flags(flags: list[np.ndarray]) -> np.ndarray:
    """Worst flag per sample (QARTOD aggregate): fail > suspect > pass > not evaluated; 9 missing.

    Examples
    --------
    >>> aggregate_flags([np.array([1, 2, 3, 9]), np.array([2, 2, 4, 9])]).tolist()
    [1, 2, 4, 9]
    """
    stack = np.stack([np.asarray(f, dtype=np.uint8) for f in flags])
    rank = np.select(
        [stack == FAIL, stack == SUSPECT, stack == PASS, stack == NOT_EVALUATED],
        [4, 3, 2, 1],
        0,
    )
    best = rank.max(axis=0)
    out = np.choose(best, [MISSING, NOT_EVALUATED, PASS, SUSPECT, FAIL]).astype(np.uint8)
    return np.where((stack == MISSING).any(axis=0), MISSING, out).astype(np.uint8)


# ------------------------------------------------------------------ raw-cast preparation
def in_air_array(
    depth: ArrayLike, pressure: ArrayLike | None = None, *, min_pressure: float = 0.0
) -> np.ndarray:
    """Samples taken in air: depth above the surface or pressure below ``min_pressure``.

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down].
    pressure : array_like, optional
        Sea pressure [dbar], same shape.
    min_pressure : float, default 0.0
        Samples with a pressure below this [dbar] are in air (on deck, being lowered).

    Returns
    -------
    numpy.ndarray of bool

    Notes
    -----
    Sea-Bird SBE Data Processing manual, *Loop Edit* ("use deck pressure as
    pressure offset") and the Argo QC manual's test 6 (pressure ≥ −5 dbar):
    a CTD on deck reads a sea pressure near 0 and temperatures of the air.

    Examples
    --------
    >>> in_air_array([-0.4, 0.2, 3.0], [-0.4, 0.2, 3.0]).tolist()
    [True, False, False]
    """
    z = as_float_array(depth, "depth")
    with np.errstate(invalid="ignore"):
        air = z < 0
        if pressure is not None:
            air |= as_float_array(pressure, "pressure") < float(min_pressure)
    return air


def pressure_glitch_array(
    depth: ArrayLike,
    seconds: ArrayLike | None = None,
    *,
    max_speed: float = 5.0,
    floor: float = 1.0,
    window: int = 5,
) -> np.ndarray:
    """Isolated depth (pressure) values no vehicle can reach: jumps from the running median.

    Parameters
    ----------
    depth : array_like
        Depth [m] in time order, 1-D.
    seconds : array_like, optional
        Time of each sample [s]; without it each step counts as one second.
    max_speed : float, default 5.0
        Largest vertical speed of an instrument [m/s] (a CTD on a winch falls at
        ≤ 2 m/s, ship heave adds ≤ 2 m/s).
    floor : float, default 1.0
        Smallest flagged departure [m] (pressure noise and heave at 24 Hz stay well below).
    window : int, default 5
        Running-median window [samples]: up to ``window // 2`` bad scans in a row are caught.

    Returns
    -------
    numpy.ndarray of bool
        True where ``|z − median_window(z)| > floor + max_speed · (window // 2) · dt``.

    Notes
    -----
    Sea-Bird's *Wild Edit* (SBE Data Processing manual) marks scans far from the
    mean of their block; a pressure sensor's glitch (a −26 730 dbar scan in a
    24 Hz SBE 9 cast, a first scan at 164 dbar) is a single scan, so a short
    running median of the depth is the robust reference.  NaN depths are not flagged.

    Examples
    --------
    >>> z = [1.0, 1.05, 1.1, -26730.0, 1.2, 1.25, 1.3]
    >>> np.flatnonzero(pressure_glitch_array(z, np.arange(7) / 24)).tolist()
    [3]
    """
    z = as_float_array(depth, "depth", ndim=1)
    check_positive(max_speed, "max_speed")
    check_positive(floor, "floor")
    out = np.zeros(z.shape, dtype=bool)
    ok = np.flatnonzero(np.isfinite(z))
    if ok.size < 3:
        return out
    zz = z[ok]
    med = ndimage.median_filter(zz, size=int(window), mode="mirror")
    if seconds is None:
        dt = np.ones_like(zz)
    else:
        s = as_float_array(seconds, "seconds", ndim=1)[ok]
        step = np.abs(np.diff(s))
        dt = np.r_[step, step[-1:]] if step.size else np.ones(1)
        dt = np.where(np.isfinite(dt), dt, 1.0)
    limit = floor + max_speed * (int(window) // 2) * dt
    out[ok] = np.abs(zz - med) > limit
    return out


@dataclass(frozen=True)
class LoopEdit:
    """Result of :func:`loop_edit_array` (boolean masks over the samples).

    Attributes
    ----------
    surface_soak : numpy.ndarray of bool
        Samples before the down leg starts (deck, soak, the rise after the soak).
    loop : numpy.ndarray of bool
        Samples of the down leg that move too slowly or re-cross depths already
        sampled (loops, ship heave).
    not_down_leg : numpy.ndarray of bool
        Samples after the bottom of the cast (the up leg).
    start, bottom : int
        Index of the first and of the deepest sample of the down leg (−1: no down leg).
    min_velocity : float
        Descent-rate threshold used [m/s] (NaN: no time, velocity rule off).
    soak_depth : float
        Median depth of the soak samples [m] (NaN when there is no soak).
    """

    surface_soak: np.ndarray
    loop: np.ndarray
    not_down_leg: np.ndarray
    start: int
    bottom: int
    min_velocity: float
    soak_depth: float


def loop_edit_array(
    depth: ArrayLike,
    seconds: ArrayLike | None = None,
    *,
    valid: ArrayLike | None = None,
    min_velocity: float | None = None,
    velocity_fraction: float = 0.2,
    velocity_window: float = 1.0,
    max_soak_depth: float = 20.0,
    soak_tolerance: float = 0.5,
    min_span: float = 2.0,
) -> LoopEdit:
    """Select the down leg of a raw cast as SBE Data Processing's *Loop Edit* does.

    Parameters
    ----------
    depth : array_like
        Depth [m] in time order, 1-D.
    seconds : array_like, optional
        Time of each sample [s]; without it the minimum-velocity rule is off.
    valid : array_like of bool, optional
        Samples to consider (e.g. not in air, not a glitch); the others get no flag here.
    min_velocity : float, optional
        Fixed minimum descent rate [m/s] (Sea-Bird's "fixed minimum velocity",
        typically 0.25 m/s for a ship CTD).  Default: ``velocity_fraction`` of the
        median descent rate of the down leg (Sea-Bird's "percent of mean speed"),
        which suits a slow hand-lowered profiler as well as a 1 m/s SBE 9.
    velocity_fraction : float, default 0.2
        See ``min_velocity``.
    velocity_window : float, default 1.0
        Duration over which the descent rate is computed (centred difference) [s].
    max_soak_depth : float, default 20.0
        A reversal after a first descent no deeper than this [m] ends a surface
        soak (the instrument goes down to the soak depth, waits, rises, then starts
        the cast); deeper reversals are loops of the down leg.
    soak_tolerance : float, default 0.5
        A soak is a stay of at least 10 s within ``soak_tolerance`` [m] of one
        depth (shallower than ``max_soak_depth`` and than half the bottom depth)
        before the bottom; the down leg
        starts where the last one ends, so a soak just below the surface (heaving
        by a few decimetres) is left out whatever its depth.
    min_span : float, default 2.0
        Smallest excursion that counts as a leg [m] (:func:`ctdkit.legs.find_legs`).

    Returns
    -------
    LoopEdit

    Notes
    -----
    SBE Data Processing manual, module *Loop Edit*: scans are marked bad when
    the CTD's velocity is below the minimum velocity, or when the pressure is
    less than the largest pressure already reached (a loop: the CTD went back
    up with the ship's heave and re-samples water it stirred), and, with
    "remove surface soak", every scan before the start of the down cast after
    the soak.  Here the down leg is the leg (of ``find_legs``) holding the
    deepest valid sample; earlier down legs no deeper than ``max_soak_depth``
    are the soak, deeper ones are joined to the down leg (their reversals are
    loops).  Samples after the bottom are the up leg.

    Examples
    --------
    >>> down, soak, rise = np.linspace(0, 8, 9), np.full(20, 8.0), np.linspace(8, 1, 8)
    >>> z = np.r_[down, soak, rise, np.linspace(1, 30, 30)]
    >>> r = loop_edit_array(z, np.arange(z.size, dtype=float))
    >>> r.start, r.bottom, int(r.surface_soak.sum())
    (38, 66, 38)
    """
    z_all = as_float_array(depth, "depth", ndim=1)
    n = z_all.size
    use = np.isfinite(z_all)
    if valid is not None:
        use &= np.asarray(valid, dtype=bool)
    empty = np.zeros(n, dtype=bool)
    idx = np.flatnonzero(use)
    none = LoopEdit(empty, empty.copy(), empty.copy(), -1, -1, float("nan"), float("nan"))
    if idx.size < 3:
        return none
    z = z_all[idx]
    legs = find_legs(z, min_span=min_span)
    if legs.n_legs == 0:
        return none
    smooth = ndimage.median_filter(z, size=5, mode="nearest") if z.size >= 5 else z
    ibot = int(np.argmax(np.where(legs.leg >= 0, smooth, -np.inf)))
    main = int(legs.leg[ibot])
    if legs.direction[main] < 0:  # the deepest point ends an up leg only when nothing precedes
        return none
    first = main
    while first >= 2 and legs.direction[first - 2] > 0:  # walk back over loops
        prev_max = float(np.max(smooth[legs.leg == first - 2]))
        if prev_max <= max_soak_depth:
            break  # a shallow first descent followed by a rise: the surface soak
        first -= 2
    lo = int(np.flatnonzero(legs.leg == first)[0])
    hi = ibot
    s = None if seconds is None else as_float_array(seconds, "seconds", ndim=1)[idx]
    if s is not None and np.isfinite(s).all() and z.size > 2:
        lo = max(lo, _end_of_last_dwell(smooth, s, lo, hi, soak_tolerance, max_soak_depth))
    soak = np.zeros(z.size, dtype=bool)
    soak[:lo] = True
    after = np.zeros(z.size, dtype=bool)
    after[hi + 1 :] = True
    seg = slice(lo, hi + 1)
    loop = np.zeros(z.size, dtype=bool)
    # re-crossing depths already sampled, on the depth median-smoothed over ~0.25 s
    # (at 24 Hz pressure noise is no loop; a 4 Hz or slower record is used as it is)
    zl = z
    if s is not None and np.isfinite(s).all() and z.size > 2:
        width = int(round(0.25 / max(float(np.median(np.diff(s))), 1e-9)))
        if width >= 3:
            zl = ndimage.median_filter(z, size=width | 1, mode="nearest")
    run_max = np.maximum.accumulate(zl[seg])
    loop[seg] = zl[seg] < run_max - 0.02
    vmin = float("nan")
    if s is not None:
        if np.isfinite(s[seg]).all() and hi - lo >= 2:
            w = check_positive(velocity_window, "velocity_window")
            dt = float(np.median(np.diff(s[seg]))) or 1.0
            h = max(1, int(round(w / dt / 2)))
            k = np.arange(lo, hi + 1)
            a, b = np.clip(k - h, lo, hi), np.clip(k + h, lo, hi)
            with np.errstate(invalid="ignore", divide="ignore"):
                v = (zl[b] - zl[a]) / (s[b] - s[a])
            if min_velocity is None:
                rate = float(np.nanmedian(v[v > 0])) if (v > 0).any() else 0.0
                vmin = velocity_fraction * rate
            else:
                vmin = check_positive(min_velocity, "min_velocity", allow_zero=True)
            loop[seg] |= ~(v >= vmin)
    loop[lo] = loop[hi] = False  # the ends of the leg are kept
    soak_depth = float(np.median(z[:lo])) if lo else float("nan")
    full = [np.zeros(n, dtype=bool) for _ in range(3)]
    for f, part in zip(full, (soak, loop, after), strict=True):
        f[idx] = part
    return LoopEdit(full[0], full[1], full[2], int(idx[lo]), int(idx[ibot]), vmin, soak_depth)


def _end_of_last_dwell(
    z: np.ndarray,
    s: np.ndarray,
    lo: int,
    hi: int,
    tol: float,
    max_depth: float,
    dwell: float = 10.0,
) -> int:
    """Index where the last stay of ``dwell`` s within ``tol`` of one depth ends (else ``lo``)."""
    dt = float(np.median(np.diff(s))) if s.size > 1 else 1.0
    w = max(2, int(round(dwell / dt)) if dt > 0 else 2)
    seg = z[lo : hi + 1]
    if seg.size <= w:
        return lo
    # range of the depth over the window ending at each sample
    top = ndimage.maximum_filter1d(seg, size=w, origin=(w - 1) // 2, mode="nearest")
    bot = ndimage.minimum_filter1d(seg, size=w, origin=(w - 1) // 2, mode="nearest")
    still = (top - bot <= 2 * tol) & (seg <= min(max_depth, 0.5 * float(seg[-1])))
    still[: w - 1] = False  # windows that reach before the leg
    hits = np.flatnonzero(still)
    return lo + int(hits[-1]) if hits.size else lo


# ------------------------------------------------------------------ Argo real-time tests
def _by_pressure_limit(p: np.ndarray, shallow: float, deep: float) -> np.ndarray:
    return np.where(p < 500.0, shallow, deep)


def _three_point(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``|V2 − (V3 + V1)/2|`` and ``|(V3 − V1)/2|`` at each interior level (NaN at the ends)."""
    mid = np.full(v.shape, np.nan)
    half = np.full(v.shape, np.nan)
    mid[..., 1:-1] = np.abs(v[..., 1:-1] - (v[..., 2:] + v[..., :-2]) / 2)
    half[..., 1:-1] = np.abs((v[..., 2:] - v[..., :-2]) / 2)
    return mid, half


def _argo_flags(bad: np.ndarray, v: np.ndarray, evaluated: np.ndarray, code: int) -> np.ndarray:
    out = np.where(evaluated, PASS, NOT_EVALUATED).astype(np.uint8)
    out[bad & evaluated] = code
    out[~np.isfinite(v)] = MISSING
    return out


def argo_spike_array(
    values: ArrayLike, pressure: ArrayLike, *, shallow: float = 6.0, deep: float = 2.0
) -> np.ndarray:
    """Argo real-time test 9 (spike): ``|V2 − (V3+V1)/2| − |(V3−V1)/2|`` above a limit fails.

    Parameters
    ----------
    values : array_like
        Temperature [°C] (or salinity) of a profile ordered by pressure, shape ``(..., n)``.
    pressure : array_like
        Pressure [dbar] (or depth [m]), broadcastable.
    shallow, deep : float, default 6.0 and 2.0
        Limits above and below 500 dbar (temperature, °C; salinity uses 0.9 and 0.3).

    Returns
    -------
    numpy.ndarray of uint8
        QARTOD scale: 4 for a spike, 1 otherwise, 2 at the end levels, 9 where missing.

    Notes
    -----
    Argo Quality Control Manual for CTD and Trajectory Data (Wong et al.), test 9.
    The limits are for levels a few dbar apart; the test is made for profiles.

    Examples
    --------
    >>> argo_spike_array([20.0, 20.0, 28.0, 19.9, 19.8], [0, 2, 4, 6, 8]).tolist()
    [2, 1, 4, 1, 2]
    """
    v = as_float_array(values, "values", min_size=1)
    p = np.broadcast_to(as_float_array(pressure, "pressure"), v.shape)
    mid, half = _three_point(v)
    with np.errstate(invalid="ignore"):
        bad = mid - half > _by_pressure_limit(p, shallow, deep)
    return _argo_flags(bad, v, np.isfinite(mid), FAIL)


def argo_gradient_array(
    values: ArrayLike, pressure: ArrayLike, *, shallow: float = 9.0, deep: float = 3.0
) -> np.ndarray:
    """Argo real-time test 11 (gradient): ``|V2 − (V3+V1)/2|`` above a limit fails.

    Limits 9 °C above and 3 °C below 500 dbar (temperature; salinity 1.5 and 0.5).
    Argo Quality Control Manual for CTD and Trajectory Data, test 11.

    Examples
    --------
    >>> argo_gradient_array([20.0, 20.0, 30.0, 19.9, 19.8], [0, 2, 4, 6, 8]).tolist()
    [2, 1, 4, 1, 2]
    """
    v = as_float_array(values, "values", min_size=1)
    p = np.broadcast_to(as_float_array(pressure, "pressure"), v.shape)
    mid, _ = _three_point(v)
    with np.errstate(invalid="ignore"):
        bad = mid > _by_pressure_limit(p, shallow, deep)
    return _argo_flags(bad, v, np.isfinite(mid), FAIL)


def argo_pressure_increasing_array(pressure: ArrayLike) -> np.ndarray:
    """Argo real-time test 8 (pressure increasing): levels not deeper than the deepest before fail.

    Examples
    --------
    >>> argo_pressure_increasing_array([0.0, 2.0, 1.5, 4.0, 4.0]).tolist()
    [1, 1, 4, 1, 4]
    """
    p = as_float_array(pressure, "pressure", min_size=1)
    with np.errstate(invalid="ignore"):
        before = np.fmax.accumulate(np.where(np.isfinite(p), p, -np.inf), axis=-1)
        bad = np.zeros(p.shape, dtype=bool)
        bad[..., 1:] = p[..., 1:] <= before[..., :-1]
    return _argo_flags(bad, p, np.ones(p.shape, dtype=bool), FAIL)


def argo_stuck_value_array(values: ArrayLike) -> np.ndarray:
    """Argo real-time test 13 (stuck value): every level of the profile has the same value.

    Examples
    --------
    >>> argo_stuck_value_array([[5.0, 5.0, 5.0], [5.0, 4.0, 3.0]]).tolist()
    [[4, 4, 4], [1, 1, 1]]
    """
    v = as_float_array(values, "values", min_size=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN profiles
        lo, hi = np.nanmin(v, axis=-1, keepdims=True), np.nanmax(v, axis=-1, keepdims=True)
    count = np.isfinite(v).sum(axis=-1, keepdims=True)
    bad = np.broadcast_to((lo == hi) & (count > 1), v.shape)
    return _argo_flags(bad, v, np.broadcast_to(count > 1, v.shape), FAIL)


def argo_density_inversion_array(
    sigma0: ArrayLike, pressure: ArrayLike, *, threshold: float = 0.03
) -> np.ndarray:
    """Argo real-time test 14 (density inversion): σθ falling by more than 0.03 kg/m³ downward.

    Both levels of an inversion fail (4), compared with the level above and with
    the level below, the manual's action for temperature and salinity.

    Examples
    --------
    >>> argo_density_inversion_array([25.0, 25.1, 25.0, 25.3], [0, 2, 4, 6]).tolist()
    [1, 4, 4, 1]
    """
    s = as_float_array(sigma0, "sigma0", min_size=1)
    p = np.broadcast_to(as_float_array(pressure, "pressure"), s.shape)
    with np.errstate(invalid="ignore"):
        down = np.sign(np.diff(p, axis=-1)) * np.diff(s, axis=-1) < -threshold
    bad = np.zeros(s.shape, dtype=bool)
    bad[..., 1:] |= down
    bad[..., :-1] |= down
    return _argo_flags(bad, s, np.ones(s.shape, dtype=bool), FAIL)


# ------------------------------------------------------------- thermistor chains along time
def _running_median_time(v: np.ndarray, window: int) -> np.ndarray:
    """Running median along axis 0 (time), NaN-aware, ends reflected."""
    half = window // 2
    padded = np.concatenate([v[half:0:-1], v, v[-2 : -half - 2 : -1]], axis=0)
    win = np.lib.stride_tricks.sliding_window_view(padded, window, axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmedian(win, axis=-1)


def chain_spike_array(
    temperature: ArrayLike, *, window: int = 5, suspect: float = 2.0, fail: float = 4.0
) -> np.ndarray:
    """Spike test of each sensor of a chain along time: departure from its running median.

    Parameters
    ----------
    temperature : array_like
        Temperature [°C], shape ``(time, sensor)``.
    window : int, default 5
        Running-median window along time [records] (5 daily records: a week).
    suspect, fail : float, default 2.0 and 4.0
        Departures [°C] flagged 3 and 4.  In the clean Sparkling Lake chain
        (daily means, 2009) no sensor departs from its 5-day running median by
        more than 1.08 °C, and no day-to-day change exceeds 1.85 °C.

    Returns
    -------
    numpy.ndarray of uint8
        QARTOD scale.

    Notes
    -----
    IOOS QARTOD T/S manual, test 6 (spike), applied along time as for a moored sensor.

    Examples
    --------
    >>> t = np.full((9, 2), 10.0)
    >>> t[4, 1] = 16.0
    >>> chain_spike_array(t)[:, 1].tolist()
    [1, 1, 1, 1, 4, 1, 1, 1, 1]
    """
    v = as_float_array(temperature, "temperature", ndim=2)
    if v.shape[0] < window:
        return np.where(np.isfinite(v), NOT_EVALUATED, MISSING).astype(np.uint8)
    r = np.abs(v - _running_median_time(v, int(window)))
    out = np.full(v.shape, PASS, dtype=np.uint8)
    with np.errstate(invalid="ignore"):
        out[r > suspect] = SUSPECT
        out[r > fail] = FAIL
    out[~np.isfinite(v)] = MISSING
    return out


def chain_flat_line_array(
    temperature: ArrayLike, *, suspect: int = 5, fail: int = 10
) -> np.ndarray:
    """Flat-line test of each sensor along time: runs of identical values.

    Parameters
    ----------
    temperature : array_like
        Temperature [°C], shape ``(time, sensor)``.
    suspect, fail : int, default 5 and 10
        Length of a run of exactly equal consecutive records flagged 3 and 4
        (a daily mean never repeats to the last digit for a week).

    Notes
    -----
    IOOS QARTOD T/S manual, test 8 (flat line); tolerance 0 (exact repeats).

    Examples
    --------
    >>> t = np.c_[np.arange(12.0), np.r_[np.arange(4.0), np.full(8, 3.0)]]
    >>> chain_flat_line_array(t)[:, 1].tolist()
    [1, 1, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3]
    """
    v = as_float_array(temperature, "temperature", ndim=2)
    out = np.full(v.shape, PASS, dtype=np.uint8)
    for j in range(v.shape[1]):
        col = v[:, j]
        same = np.r_[False, col[1:] == col[:-1]]
        run = np.cumsum(~same) - 1
        length = np.bincount(run)[run]
        out[length >= suspect, j] = SUSPECT
        out[length >= fail, j] = FAIL
    out[~np.isfinite(v)] = MISSING
    return out


def chain_row_array(
    temperature: ArrayLike, *, window: int = 5, threshold: float = 1.0, fraction: float = 0.8
) -> np.ndarray:
    """Whole-profile test of a chain: a record where (nearly) every sensor is off at once.

    Parameters
    ----------
    temperature : array_like
        Temperature [°C], shape ``(time, sensor)``.
    window : int, default 5
        Running-median window along time [records].
    threshold : float, default 1.0
        Departure from the sensor's running median [°C] that counts as "off".
    fraction : float, default 0.8
        Share of the record's valid sensors that must be off for the whole record
        to fail (4).  Weather moves the top sensors together and the thermocline
        moves the middle ones, never all of them at once (in the clean Sparkling
        Lake chain at most 5 % of a day's sensors are 1 °C off); a logger fault,
        a wrong time stamp or a unit error does.

    Returns
    -------
    numpy.ndarray of uint8
        QARTOD scale, the same flag for every sensor of a record (9 where missing).

    Examples
    --------
    >>> t = np.tile(np.linspace(20.0, 5.0, 6), (9, 1))
    >>> t[4] += 3.0
    >>> chain_row_array(t)[:, 0].tolist()
    [1, 1, 1, 1, 4, 1, 1, 1, 1]
    """
    v = as_float_array(temperature, "temperature", ndim=2)
    if v.shape[0] < window:
        return np.where(np.isfinite(v), NOT_EVALUATED, MISSING).astype(np.uint8)
    off = np.abs(v - _running_median_time(v, int(window))) > threshold
    valid = np.isfinite(v).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        bad = (off.sum(axis=1) >= fraction * valid) & (valid >= 2)
    out = np.where(bad[:, None], FAIL, PASS).astype(np.uint8) * np.ones(v.shape, dtype=np.uint8)
    out[~np.isfinite(v)] = MISSING
    return out


#: Name of the per-sample flag variable written by :func:`prepare`.
PREPARE_FLAG = "prepare_flag"
#: Reason -> bit of ``prepare_flag`` (0 = a sample of the down profile).
PREPARE_BITS: dict[str, int] = {
    "in_air": 1,
    "pressure_glitch": 2,
    "surface_soak": 4,
    "loop": 8,
    "not_down_leg": 16,
}
#: Bits of ``prepare_flag`` that mark bad data (the others: good water, not the down profile).
PREPARE_BAD = PREPARE_BITS["in_air"] | PREPARE_BITS["pressure_glitch"]
#: Flag schemes in QARTOD's scale written next to ``qc_flag``
#: (aggregate ``<variable>_<scheme>_flag``).
FLAG_SCHEMES = ("qartod", "argo", "chain")


def scheme_flag_name(variable: str, scheme: str, test: str | None = None) -> str:
    """``<variable>_<scheme>_flag`` (aggregate) or ``<variable>_<scheme>_<test>``.

    Examples
    --------
    >>> scheme_flag_name("temperature", "qartod"), scheme_flag_name("temperature", "argo", "spike")
    ('temperature_qartod_flag', 'temperature_argo_spike')
    """
    return f"{variable}_{scheme}_{'flag' if test is None else test}"
