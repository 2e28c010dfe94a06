r"""The built-in trackers compiled into the closed loop: state vector, named slots, one loop.

:func:`ctdkit.trackers.track` runs a built-in tracker (``esc-newton``,
``esc-scan``, ``esc-profile``, ``esc-rescan``, ``threshold``, ``peak``, ``band``,
and the benchmark bound :class:`~ctdkit.trackers.oracle.OracleTracker`) through
:func:`run_tracker`: the tracker's step logic, the reference ramp between two
samples and the compiled plant (:func:`ctdkit.esc.plant.simulate`) in one
compiled loop, which never returns to Python between samples.

The tracker is a parameter vector (:func:`pack`, slots of :class:`TP`), a
state vector (slots of :class:`TS`) and a bin table (rows :data:`SUM0`,
:data:`CNT0` for the yo-yo's current leg and :data:`SUM1`, :data:`CNT1` for
the full profile, one column per depth bin ``[k·bin_size, (k+1)·bin_size)``
from ``k = p[KMIN]``; the oracle's table holds its truth instead: times, depths).
Each function here is the compiled twin of one method of the Python classes
(:class:`~ctdkit.trackers.base.Ramp`,
:class:`~ctdkit.trackers.base.LegBins`, :class:`~ctdkit.trackers.base.BinnedLeg`,
:class:`~ctdkit.trackers.base.FullProfile`,
:class:`~ctdkit.trackers.newton.NewtonESC`, ...; :func:`rescan_step` wraps
:func:`profiled_step` with the fade watch of
:class:`~ctdkit.trackers.rescan.RescanESC`), whose :meth:`step` is the
reference: the tests run both on synthetic, time-varying and real fields and
require the same trajectories (to 1e-12 m).  ``min``/``max`` keep Python's
argument order (:func:`pmin`, :func:`pmax`) and means use numpy's pairwise sum
(:func:`pairwise_sum`), so the numbers are the same to the last bit in practice.

This module imports numba when it is imported (it is loaded by
:mod:`ctdkit.trackers.simulate`, never at ``import ctdkit``).  Without numba
the same source runs interpreted (same numbers, no speed-up).
"""

from __future__ import annotations

import math

import numpy as np

from ctdkit._numba import jit
from ctdkit._typing import FloatArray
from ctdkit.esc.plant import Y_NEXT, simulate
from ctdkit.trackers.base import Tracker
from ctdkit.trackers.newton import NewtonESC, ProfiledNewtonESC
from ctdkit.trackers.oracle import OracleTracker
from ctdkit.trackers.rescan import RescanESC
from ctdkit.trackers.yoyo import (
    AverageGradientBandTracker,
    GradientThresholdTracker,
    PeakGradientTracker,
)

__all__ = ["KINDS", "TP", "TS", "pack", "run_tracker", "tracker_reset", "tracker_step", "unpack"]

# Kinds of tracker (slot KIND of the parameter vector).
NEWTON, PROFILED, THRESHOLD, PEAK, BAND, RESCANNING, ORACLE = range(7)

# Named slots of the parameter vector.
KIND, TOP, BOT, SPEED, TOL, BIN, KMIN, NBINS = range(8)
OMEGA_N, A2_N, KNEWTON, VMAX, TRUST, MEMORY, WARMUP, FLAT = range(8, 16)
SRANGE, RESCAN, GREF, THRTC, THRBOT, THRTOP, ZSPAN = range(16, 23)
FRACTION, EXTENSION, GMIN, REPROFILE, MINBAND = range(23, 28)  # FRACTION: also esc-rescan's
RRANGE, WMEMORY, SETTLE, EVERY = range(28, 32)
DELAY = 32  # the oracle's information delay [s]
BACKOFF = 33  # esc-rescan: growth of the timer after a re-scan that found the same peak
TPSIZE = 34

# Named slots of the state vector.
EST, MODE, RT, RZREF, RTARGET, CUR0, CUR1 = range(7)
PFDONE, PFREC, PFFIRST, PFLAST = range(7, 11)
NEST, NORIGIN, NT0, NT, NSWEEP, NMODE, NC0, NC1, NC2, NLO, NHI = range(11, 22)
NSUM = 22  # 8 exponentially weighted sums follow: Σw, Σu, Σu², Σu³, Σu⁴, Σy, Σuy, Σu²y
TNEWTON, GCUR, DOWN, DETECTED, EXIT, YTOP, YBOT, MEAN, TPROFILE, OVERFLOW = range(30, 40)
SCANR, WMEAN, WBEST, THAND, TLAST, RESCANS, INTERVAL, BEFORE = range(40, 48)
TSSIZE = 48

# Rows of the bin table: sums and counts of the yo-yo leg (0) and of the full profile (1).
SUM0, CNT0, SUM1, CNT1 = range(4)
YOYO_LEG, PROFILE_LEG = 0, 1  # ``leg`` of the bin functions: rows SUM0/CNT0 + 2·leg

# Values of the MODE slot (profiled ESC and yo-yo trackers) and of NMODE (Newton ESC).
M_PROFILE, M_TRANSIT, M_NEWTON, M_TRACK = range(4)
N_WARMUP, N_NEWTON, N_SWEEP, N_CLIMB = range(4)
MODE_NAMES = ("profile", "transit", "newton", "track")
NEWTON_MODE_NAMES = ("warmup", "newton", "sweep", "climb")

#: The built-in tracker classes run by :func:`run_tracker` (exact types: a subclass
#: may override ``step``, so it runs through its Python ``step``).
KINDS: dict[type, int] = {
    NewtonESC: NEWTON,
    ProfiledNewtonESC: PROFILED,
    GradientThresholdTracker: THRESHOLD,
    PeakGradientTracker: PEAK,
    AverageGradientBandTracker: BAND,
    RescanESC: RESCANNING,
    OracleTracker: ORACLE,
}


class TP:
    """Named slots of the tracker parameter vector (:func:`pack`)."""

    KIND, TOP, BOT, SPEED, TOL, BIN, KMIN, NBINS = KIND, TOP, BOT, SPEED, TOL, BIN, KMIN, NBINS
    OMEGA, A2, K_NEWTON, V_MAX, TRUST, MEMORY, WARMUP, FLAT = (
        OMEGA_N,
        A2_N,
        KNEWTON,
        VMAX,
        TRUST,
        MEMORY,
        WARMUP,
        FLAT,
    )
    SEARCH_RANGE, RESCAN, G_REF, THR_TC, THR_BOT, THR_TOP, Z_SPAN = (
        SRANGE,
        RESCAN,
        GREF,
        THRTC,
        THRBOT,
        THRTOP,
        ZSPAN,
    )
    FRACTION, EXTENSION, G_MIN, REPROFILE, MIN_BAND = FRACTION, EXTENSION, GMIN, REPROFILE, MINBAND
    RESCAN_RANGE, WATCH_MEMORY, SETTLE, EVERY = RRANGE, WMEMORY, SETTLE, EVERY
    DELAY, BACKOFF = DELAY, BACKOFF
    SIZE = TPSIZE


class TS:
    """Named slots of the tracker state vector."""

    ESTIMATE, MODE, RAMP_T, RAMP_ZREF, RAMP_TARGET, CURRENT_LEG, CURRENT_PROFILE = (
        EST,
        MODE,
        RT,
        RZREF,
        RTARGET,
        CUR0,
        CUR1,
    )
    PROFILE_DONE, PROFILE_RECORDING, PROFILE_FIRST, PROFILE_LAST = PFDONE, PFREC, PFFIRST, PFLAST
    NEWTON_ESTIMATE, ORIGIN, T0, T, SWEEP, NEWTON_MODE = NEST, NORIGIN, NT0, NT, NSWEEP, NMODE
    C0, C1, C2, LO, HI, SUMS = NC0, NC1, NC2, NLO, NHI, NSUM
    T_NEWTON, G, DOWN, DETECTED, EXIT, TOP, BOTTOM = TNEWTON, GCUR, DOWN, DETECTED, EXIT, YTOP, YBOT
    MEAN, T_PROFILE, OVERFLOW = MEAN, TPROFILE, OVERFLOW
    SEARCH_RANGE, WATCH_MEAN, WATCH_BEST, T_HAND, T_LAST, RESCANS, INTERVAL, BEFORE = (
        SCANR,
        WMEAN,
        WBEST,
        THAND,
        TLAST,
        RESCANS,
        INTERVAL,
        BEFORE,
    )
    SIZE = TSSIZE


def _nan(v: float | None) -> float:
    return math.nan if v is None else float(v)


def pack(tracker: Tracker, margin: float = 10.0) -> FloatArray | None:
    """The parameter vector of a built-in tracker (slots :class:`TP`); None for any other class.

    The bin table spans the tracker's limits widened by their range plus
    ``margin`` [m] on each side (the vehicle never gets that far past them).

    Examples
    --------
    >>> p = pack(NewtonESC(a2=0.5))
    >>> int(p[TP.KIND]) == KINDS[NewtonESC], float(p[TP.A2])
    (True, 0.5)
    >>> pack(Tracker()) is None
    True
    """
    kind = KINDS.get(type(tracker))
    if kind is None:
        return None
    outer, tracker = tracker, getattr(tracker, "first", tracker)  # esc-rescan: its first scan
    p = np.full(TPSIZE, math.nan)
    p[KIND], p[TOP], p[BOT] = kind, tracker.z_top, tracker.z_bottom
    newton = tracker if kind == NEWTON else getattr(tracker, "newton", None)
    if newton is not None:
        p[OMEGA_N], p[A2_N], p[KNEWTON], p[VMAX] = (
            newton.omega,
            newton.a2,
            newton.k_newton,
            newton.v_max,
        )
        p[TRUST], p[MEMORY], p[WARMUP], p[FLAT] = (
            newton.trust,
            newton.memory,
            newton.warmup,
            newton.flat_gradient,
        )
    if kind == ORACLE:
        o: OracleTracker = tracker  # type: ignore[assignment]
        p[SPEED], p[DELAY], p[NBINS] = o.ramp.speed, o.delay, o.times.size
        return p
    if kind != NEWTON:
        t: ProfiledNewtonESC | GradientThresholdTracker = tracker  # type: ignore[assignment]
        p[SPEED], p[TOL], p[BIN] = t.ramp.speed, t.tolerance, t.profile.bins.bin_size
        pad = (t.z_bottom - t.z_top) + margin
        kmin = math.floor((t.z_top - pad) / p[BIN])
        p[KMIN], p[NBINS] = kmin, math.floor((t.z_bottom + pad) / p[BIN]) - kmin + 1
    if kind in (PROFILED, RESCANNING):
        p[SRANGE], p[RESCAN] = _nan(tracker.search_range), _nan(tracker.rescan)
    if kind == RESCANNING:
        r: RescanESC = outer  # type: ignore[assignment]
        p[RRANGE], p[FRACTION], p[WMEMORY], p[SETTLE], p[EVERY], p[BACKOFF] = (
            _nan(r.again.search_range),
            r.fraction,
            r.memory,
            r.settle,
            _nan(r.every),
            r.backoff,
        )
    elif kind == THRESHOLD:
        p[GREF], p[THRTC], p[THRBOT], p[THRTOP], p[ZSPAN] = (
            _nan(tracker.g_ref),
            tracker.thr_tc,
            tracker.thr_bot,
            tracker.thr_top,
            tracker.z_span,
        )
    elif kind == PEAK:
        p[GREF], p[FRACTION], p[EXTENSION], p[GMIN] = (
            _nan(tracker.g_ref),
            tracker.fraction,
            tracker.extension,
            tracker.g_min,
        )
    elif kind == BAND:
        p[REPROFILE], p[MINBAND] = tracker.reprofile_period, tracker.min_band
    return p


def new_state(p: FloatArray, tracker: Tracker | None = None) -> tuple[FloatArray, FloatArray]:
    """Empty state vector and bin table for the parameters ``p``.

    The oracle's "bin table" is its truth table (rows: times [s], depths [m]; ``tracker``).
    """
    if int(p[KIND]) == ORACLE:
        o: OracleTracker = tracker  # type: ignore[assignment]
        return np.zeros(TSSIZE), np.ascontiguousarray(np.vstack([o.times, o.z_true]))
    nb = 0 if math.isnan(p[NBINS]) else int(p[NBINS])
    return np.zeros(TSSIZE), np.zeros((4, nb))


def unpack(tracker: Tracker, p: FloatArray, s: FloatArray) -> None:
    """Copy the estimate and mode of the state ``s`` to ``tracker`` (its Python twin).

    Also Newton ESC's fit ``coefficients`` and esc-rescan's count of ``rescans``.
    """
    kind = int(p[KIND])
    tracker.estimate = float(s[EST])
    if kind == ORACLE:
        return
    tracker.mode = NEWTON_MODE_NAMES[int(s[NMODE])] if kind == NEWTON else MODE_NAMES[int(s[MODE])]
    if kind == NEWTON:
        tracker.coefficients = (float(s[NC0]), float(s[NC1]), float(s[NC2]))  # type: ignore[attr-defined]
    elif kind == RESCANNING:
        tracker.rescans = int(s[RESCANS])  # type: ignore[attr-defined]


# -- Python's min/max (argument order kept) ------------------------------------------


@jit
def pmin(a, b):  # noqa: ANN001, ANN201
    """``min(a, b)`` as Python evaluates it (``a`` unless ``b < a``)."""
    return b if b < a else a


@jit
def pmax(a, b):  # noqa: ANN001, ANN201
    """``max(a, b)`` as Python evaluates it (``a`` unless ``b > a``)."""
    return b if b > a else a


@jit
def _block_sum(a, lo, n):  # noqa: ANN001, ANN202
    """The pairwise sum of numpy on a block of at most 128 values (8 accumulators)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@jit
def pairwise_sum(a, lo, n):  # noqa: ANN001, ANN201
    """``a[lo:lo + n].sum()`` with numpy's pairwise summation (the same rounding).

    Blocks of more than 128 values split in two (the first half a multiple of
    8), as numpy does; the split tree is walked with an explicit stack
    (numba cannot cache a recursive function).
    """
    if n <= 128:
        return _block_sum(a, lo, n)
    los, ns, seen = np.empty(128, np.int64), np.empty(128, np.int64), np.zeros(128, np.bool_)
    vals = np.empty(128)
    top, nv = 0, 0
    los[0], ns[0] = lo, n
    while top >= 0:
        m = ns[top]
        if m <= 128:
            vals[nv] = _block_sum(a, los[top], m)
            nv += 1
            top -= 1
        elif seen[top]:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
        else:
            seen[top] = True
            half = m // 2
            half -= half % 8
            start = los[top]
            los[top + 1], ns[top + 1], seen[top + 1] = start + half, m - half, False
            los[top + 2], ns[top + 2], seen[top + 2] = start, half, False
            top += 2
    return vals[0]


# -- Ramp ----------------------------------------------------------------------------


@jit
def ramp_reset(s, p, t, z):  # noqa: ANN001, ANN201
    """:meth:`Ramp.reset`."""
    s[RT] = t
    s[RZREF] = pmin(pmax(z, p[TOP]), p[BOT])
    s[RTARGET] = s[RZREF]


@jit
def ramp_go(s, p, target):  # noqa: ANN001, ANN201
    """:meth:`Ramp.go`."""
    s[RTARGET] = pmin(pmax(target, p[TOP]), p[BOT])


@jit
def ramp_advance(s, p, t):  # noqa: ANN001, ANN201
    """:meth:`Ramp.advance`."""
    step = p[SPEED] * pmax(t - s[RT], 0.0)
    s[RT] = t
    if s[RTARGET] > s[RZREF]:
        s[RZREF] = pmin(s[RZREF] + step, s[RTARGET])
    else:
        s[RZREF] = pmax(s[RZREF] - step, s[RTARGET])
    return s[RZREF]


@jit
def ramp_arrived(s, p, z):  # noqa: ANN001, ANN201
    """:meth:`Ramp.arrived` with the tracker's tolerance."""
    return s[RZREF] == s[RTARGET] and abs(z - s[RTARGET]) <= p[TOL]


# -- LegBins and BinnedLeg (leg 0: the yo-yo leg, leg 1: the full profile) -------------


@jit
def bins_clear(bins, s, leg):  # noqa: ANN001, ANN201
    """:meth:`LegBins.clear`."""
    bins[SUM0 + 2 * leg, :] = 0.0
    bins[CNT0 + 2 * leg, :] = 0.0
    s[CUR0 + leg] = math.nan


@jit
def bins_add(bins, s, p, leg, z, y):  # noqa: ANN001, ANN201
    """:meth:`LegBins.add`: (True, centre, mean) of a bin just left, else (False, 0, 0)."""
    if not (math.isfinite(z) and math.isfinite(y)):
        return False, 0.0, 0.0
    k = float(math.floor(z / p[BIN]))
    j = int(k - p[KMIN])
    if j < 0 or j >= bins.shape[1]:
        s[OVERFLOW] = 1.0
        return False, 0.0, 0.0
    cur = s[CUR0 + leg]
    done, centre, mean = False, 0.0, 0.0
    if not math.isnan(cur) and k != cur:
        jc = int(cur - p[KMIN])
        done = True
        centre = (cur + 0.5) * p[BIN]
        mean = bins[SUM0 + 2 * leg, jc] / bins[CNT0 + 2 * leg, jc]
    s[CUR0 + leg] = k
    bins[SUM0 + 2 * leg, j] += y
    bins[CNT0 + 2 * leg, j] += 1.0
    return done, centre, mean


@jit
def _depth(p, j):  # noqa: ANN001, ANN202
    return (j + p[KMIN] + 0.5) * p[BIN]


@jit
def _argmax(bins, leg):  # noqa: ANN001, ANN202
    """Column of the largest bin mean of a leg (the first one; -1 when empty)."""
    best, gbest = -1, 0.0
    for j in range(bins.shape[1]):
        c = bins[CNT0 + 2 * leg, j]
        if c > 0.0:
            g = bins[SUM0 + 2 * leg, j] / c
            if best < 0 or g > gbest:
                best, gbest = j, g
    return best


@jit
def _prev(bins, leg, j):  # noqa: ANN001, ANN202
    """Previous non-empty column before ``j`` (-1: none)."""
    i = j - 1
    while i >= 0 and bins[CNT0 + 2 * leg, i] == 0.0:
        i -= 1
    return i


@jit
def _next(bins, leg, j):  # noqa: ANN001, ANN202
    """Next non-empty column after ``j`` (-1: none)."""
    i = j + 1
    while i < bins.shape[1] and bins[CNT0 + 2 * leg, i] == 0.0:
        i += 1
    return i if i < bins.shape[1] else -1


@jit
def _mean_at(bins, leg, j):  # noqa: ANN001, ANN202
    return bins[SUM0 + 2 * leg, j] / bins[CNT0 + 2 * leg, j]


@jit
def leg_peak(bins, p, leg):  # noqa: ANN001, ANN201
    """:meth:`BinnedLeg.peak` of a leg: depth [m] and value of its largest bin (NaN if empty)."""
    i = _argmax(bins, leg)
    if i < 0:
        return math.nan, math.nan
    gi = _mean_at(bins, leg, i)
    zi = _depth(p, i)
    zp = zi
    a, b = _prev(bins, leg, i), _next(bins, leg, i)
    if a >= 0 and b >= 0:
        za, zb = _depth(p, a), _depth(p, b)
        up, down = zb - zi, zi - za
        if abs(up - down) <= 1e-8 + 1e-5 * abs(down):  # numpy.allclose
            ga, gb = _mean_at(bins, leg, a), _mean_at(bins, leg, b)
            curv = ga - 2 * gi + gb
            if curv < 0:
                zp += 0.5 * (ga - gb) / curv * (zb - zi)
    return zp, gi


@jit
def leg_layer(bins, p, leg, threshold, half_bin):  # noqa: ANN001, ANN201
    """:meth:`BinnedLeg.layer` of a leg: top and bottom [m] of the run above ``threshold``."""
    i = _argmax(bins, leg)
    if i < 0:
        return math.nan, math.nan
    lo = i
    a = _prev(bins, leg, lo)
    while a >= 0 and _mean_at(bins, leg, a) > threshold:
        lo = a
        a = _prev(bins, leg, lo)
    hi = i
    b = _next(bins, leg, hi)
    while b >= 0 and _mean_at(bins, leg, b) > threshold:
        hi = b
        b = _next(bins, leg, hi)
    return _depth(p, lo) - half_bin, _depth(p, hi) + half_bin


@jit
def leg_mean(bins, leg):  # noqa: ANN001, ANN201
    """``BinnedLeg.gradient.mean()`` of a leg (inf when empty, as the band tracker takes it)."""
    g = np.empty(bins.shape[1])
    n = 0
    for j in range(bins.shape[1]):
        if bins[CNT0 + 2 * leg, j] > 0.0:
            g[n] = _mean_at(bins, leg, j)
            n += 1
    if n == 0:
        return math.inf
    return pairwise_sum(g, 0, n) / n


# -- FullProfile (leg 1) -------------------------------------------------------------


@jit
def profile_start(s, p, bins, z, top, bottom):  # noqa: ANN001, ANN201
    """:meth:`FullProfile.start` (``top``/``bottom`` NaN: the limits)."""
    s[PFDONE] = 0.0
    bins_clear(bins, s, PROFILE_LEG)
    top = p[TOP] if math.isnan(top) else pmax(top, p[TOP])
    bottom = p[BOT] if math.isnan(bottom) else pmin(bottom, p[BOT])
    near_top = abs(z - top) <= abs(bottom - z)
    s[PFFIRST] = top if near_top else bottom
    s[PFLAST] = bottom if near_top else top
    rec = abs(z - s[PFFIRST]) <= p[TOL]
    s[PFREC] = 1.0 if rec else 0.0
    ramp_go(s, p, s[PFLAST] if rec else s[PFFIRST])


@jit
def profile_step(s, p, bins, t, z, y):  # noqa: ANN001, ANN201
    """:meth:`FullProfile.step`: the reference [m]; ``s[PFDONE]`` once complete."""
    if s[PFREC] != 0.0:
        bins_add(bins, s, p, PROFILE_LEG, z, y)
        if ramp_arrived(s, p, z):
            s[PFDONE] = 1.0
            s[PFREC] = 0.0
    elif s[PFDONE] == 0.0 and ramp_arrived(s, p, z):
        s[PFREC] = 1.0
        ramp_go(s, p, s[PFLAST])
    return ramp_advance(s, p, t)


# -- NewtonESC -------------------------------------------------------------------------


@jit
def newton_reset(s, p, t, z):  # noqa: ANN001, ANN201
    """:meth:`NewtonESC.reset`."""
    s[NLO], s[NHI] = p[TOP] + p[A2_N], p[BOT] - p[A2_N]
    s[NEST] = pmin(pmax(z, s[NLO]), s[NHI])
    s[NORIGIN] = s[NEST]
    s[NT0] = t
    s[NT] = t
    for i in range(8):
        s[NSUM + i] = 0.0
    s[NSWEEP] = 1.0
    s[NMODE] = N_WARMUP
    s[NC0], s[NC1], s[NC2] = math.nan, math.nan, math.nan


@jit
def newton_target(s, p, c1, c2):  # noqa: ANN001, ANN201
    """``NewtonESC._target``: where Ẑ should go from the fit (about the origin)."""
    if c2 < 0:
        vertex = -c1 / (2 * c2) + s[NORIGIN]
        if abs(vertex - s[NEST]) <= p[TRUST]:
            s[NMODE] = N_NEWTON
            return vertex
    w, su, su2, sy, suy = s[NSUM], s[NSUM + 1], s[NSUM + 2], s[NSUM + 5], s[NSUM + 6]
    slope = (w * suy - su * sy) / pmax(w * su2 - su * su, 1e-300)
    if abs(slope) * pmax(p[A2_N], 1.0) < p[FLAT]:
        s[NMODE] = N_SWEEP
        if s[NEST] >= s[NHI]:
            s[NSWEEP] = -1.0
        elif s[NEST] <= s[NLO]:
            s[NSWEEP] = 1.0
        return s[NEST] + s[NSWEEP] * p[TRUST]
    s[NMODE] = N_CLIMB
    return s[NEST] + math.copysign(p[TRUST], slope)


@jit
def newton_step(s, p, t, z, y):  # noqa: ANN001, ANN201
    """:meth:`NewtonESC.step`: update the fit and Ẑ; return the reference [m]."""
    dt = pmax(t - s[NT], 0.0)
    s[NT] = t
    lam = math.exp(-dt / p[MEMORY])
    u = z - s[NORIGIN]
    u2 = u * u
    s[NSUM] = lam * s[NSUM] + 1.0
    s[NSUM + 1] = lam * s[NSUM + 1] + u
    s[NSUM + 2] = lam * s[NSUM + 2] + u2
    s[NSUM + 3] = lam * s[NSUM + 3] + u2 * u
    s[NSUM + 4] = lam * s[NSUM + 4] + u2 * u2
    s[NSUM + 5] = lam * s[NSUM + 5] + y
    s[NSUM + 6] = lam * s[NSUM + 6] + u * y
    s[NSUM + 7] = lam * s[NSUM + 7] + u2 * y
    if t - s[NT0] >= p[WARMUP]:
        w, s1, s2, s3 = s[NSUM], s[NSUM + 1], s[NSUM + 2], s[NSUM + 3]
        s4, b0, b1, b2 = s[NSUM + 4], s[NSUM + 5], s[NSUM + 6], s[NSUM + 7]
        c00 = s2 * s4 - s3 * s3
        c01 = s2 * s3 - s1 * s4
        c02 = s1 * s3 - s2 * s2
        c11 = w * s4 - s2 * s2
        c12 = s1 * s2 - w * s3
        c22 = w * s2 - s1 * s1
        det = w * c00 + s1 * c01 + s2 * c02
        if abs(det) > 1e-12 * math.pow(pmax(w, 1e-300), 3.0):
            s[NC0] = (c00 * b0 + c01 * b1 + c02 * b2) / det
            s[NC1] = (c01 * b0 + c11 * b1 + c12 * b2) / det
            s[NC2] = (c02 * b0 + c12 * b1 + c22 * b2) / det
            rate = p[KNEWTON] * (newton_target(s, p, s[NC1], s[NC2]) - s[NEST])
            rate = pmin(pmax(rate, -p[VMAX]), p[VMAX])
            s[NEST] = pmin(pmax(s[NEST] + rate * dt, s[NLO]), s[NHI])
    ref = s[NEST] + p[A2_N] * math.sin(p[OMEGA_N] * (t - s[NT0]))
    return pmin(pmax(ref, p[TOP]), p[BOT])


# -- ProfiledNewtonESC -----------------------------------------------------------------


@jit
def profiled_scan(s, p, bins, t, z, zref):  # noqa: ANN001, ANN201
    """``ProfiledNewtonESC._scan``; half-height ``s[SCANR]`` (the running tracker's range)."""
    ramp_reset(s, p, t, zref)
    r = s[SCANR]
    profile_start(s, p, bins, z, z - r, z + r)  # NaN range: the full limits
    s[MODE] = M_PROFILE


@jit
def profiled_step(s, p, bins, t, z, y):  # noqa: ANN001, ANN201
    """:meth:`ProfiledNewtonESC.step`."""
    if s[MODE] == M_PROFILE:
        ref = profile_step(s, p, bins, t, z, y)
        if s[PFDONE] != 0.0:
            peak = leg_peak(bins, p, PROFILE_LEG)[0]
            lo, hi = p[TOP] + p[A2_N], p[BOT] - p[A2_N]
            s[EST] = peak
            ramp_go(s, p, pmin(pmax(peak, lo), hi) if math.isfinite(peak) else (lo + hi) / 2)
            s[MODE] = M_TRANSIT
        return ref
    if s[MODE] == M_TRANSIT:
        ref = ramp_advance(s, p, t)
        if ramp_arrived(s, p, z):
            newton_reset(s, p, t, s[RZREF])
            s[MODE] = M_NEWTON
            s[TNEWTON] = t
        return ref
    ref = newton_step(s, p, t, z, y)
    s[EST] = s[NEST]
    if not math.isnan(p[RESCAN]) and t - s[TNEWTON] >= p[RESCAN]:
        profiled_scan(s, p, bins, t, z, ref)
    return ref


# -- RescanESC -------------------------------------------------------------------------


@jit
def rescan_watch(s, t):  # noqa: ANN001, ANN201
    """``RescanESC._watch``: forget the gradient history at ``t``."""
    s[THAND] = math.inf
    s[TLAST] = t
    s[WMEAN] = math.nan
    s[WBEST] = 0.0


@jit
def rescan_reset(s, p, bins, t, z):  # noqa: ANN001, ANN201
    """:meth:`RescanESC.reset` (and ``ProfiledNewtonESC.reset`` with ``s[SCANR]`` set)."""
    profiled_scan(s, p, bins, t, z, z)
    s[EST] = math.nan
    s[RESCANS] = 0.0
    s[INTERVAL] = math.inf if math.isnan(p[EVERY]) else p[EVERY]
    s[BEFORE] = math.nan
    rescan_watch(s, t)


@jit
def rescan_step(s, p, bins, t, z, y):  # noqa: ANN001, ANN201
    """:meth:`RescanESC.step`: :func:`profiled_step`, then the fade watch while Newton ESC runs."""
    est = s[EST]
    ref = profiled_step(s, p, bins, t, z, y)
    if not math.isfinite(s[EST]):  # the inner tracker has none: keep the last one
        s[EST] = est
    if s[MODE] != M_NEWTON:
        return ref
    if not math.isfinite(s[THAND]):  # hand-over at this step
        s[THAND] = t
        if math.isfinite(s[BEFORE]) and not math.isnan(p[EVERY]):
            moved = abs(s[EST] - s[BEFORE]) > 1.0
            s[INTERVAL] = p[EVERY] if moved else s[INTERVAL] * p[BACKOFF]
    dt = t - s[TLAST]
    s[TLAST] = t
    if not math.isfinite(s[WMEAN]):
        s[WMEAN] = y
    else:
        s[WMEAN] += (y - s[WMEAN]) * pmin(1.0, dt / p[WMEMORY])
    if t - s[THAND] >= p[SETTLE]:
        s[WBEST] = pmax(s[WBEST], s[WMEAN])
    faded = s[WBEST] > 0 and s[WMEAN] < p[FRACTION] * s[WBEST]
    due = t - s[THAND] >= s[INTERVAL]
    if faded or due:
        s[BEFORE] = s[EST]
        s[SCANR] = p[RRANGE]  # the later traverses: RescanESC.again
        profiled_scan(s, p, bins, t, z, z)  # a new traverse from where the vehicle is
        s[RESCANS] += 1.0
        rescan_watch(s, t)
    return ref


# -- OracleTracker ---------------------------------------------------------------------


@jit
def interp1(x, xp, fp):  # noqa: ANN001, ANN201
    """``numpy.interp(x, xp, fp)`` for one ``x`` (the same formula, the same rounding)."""
    n = xp.shape[0]
    if n == 1 or x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    j = np.searchsorted(xp, x, side="right") - 1
    if x == xp[j]:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


@jit
def oracle_step(s, p, truth, t):  # noqa: ANN001, ANN201
    """:meth:`OracleTracker.step`: ramp towards the truth z*(t − delay) (rows of ``truth``)."""
    s[EST] = interp1(pmax(t - p[DELAY], 0.0), truth[0], truth[1])
    ramp_go(s, p, s[EST])
    return ramp_advance(s, p, t)


# -- the yo-yo trackers ----------------------------------------------------------------


@jit
def _away_from(p, z):  # noqa: ANN001, ANN202
    near_top = abs(z - p[TOP]) <= abs(p[BOT] - z)
    return p[BOT] if near_top else p[TOP]


@jit
def _go(s, p, target, down):  # noqa: ANN001, ANN202
    s[DOWN] = 1.0 if down else 0.0
    ramp_go(s, p, target)


@jit
def _peak_bounds(s, p, bins, leg):  # noqa: ANN001, ANN202
    """``PeakGradientTracker._bounds`` of a leg."""
    peak_z, peak_g = leg_peak(bins, p, leg)
    if not peak_g >= p[GMIN] * s[GCUR]:
        return p[TOP], p[BOT]
    s[EST] = peak_z
    top, bottom = leg_layer(bins, p, leg, p[FRACTION] * peak_g, p[BIN] / 2)
    return top - p[EXTENSION], bottom + p[EXTENSION]


@jit
def _peak_next(s, p, z, down):  # noqa: ANN001, ANN202
    """``PeakGradientTracker._next``."""
    minimum = pmax(p[EXTENSION], p[BIN])
    _go(s, p, pmax(s[YBOT], z + minimum) if down else pmin(s[YTOP], z - minimum), down)


@jit
def _begin(s, p, bins, kind, z, has_first):  # noqa: ANN001, ANN202
    """``_begin`` of the yo-yo tracker ``kind`` (the first profile in leg 1 if ``has_first``)."""
    if kind == THRESHOLD:
        s[DETECTED] = 0.0
        s[EXIT] = math.nan
        far = _away_from(p, z)
        _go(s, p, far, far == p[BOT])
    elif kind == PEAK:
        if has_first:
            s[YTOP], s[YBOT] = _peak_bounds(s, p, bins, PROFILE_LEG)
        else:
            s[YTOP], s[YBOT] = p[TOP], p[BOT]
        _peak_next(s, p, z, _away_from(p, z) == p[BOT])
    else:  # BAND
        mean = leg_mean(bins, PROFILE_LEG)
        s[MEAN] = mean
        top, bottom = leg_layer(bins, p, PROFILE_LEG, mean, p[BIN] / 2)
        if not bottom - top >= p[MINBAND]:
            mid = (top + bottom) / 2 if math.isfinite(top) else (p[TOP] + p[BOT]) / 2
            top, bottom = mid - p[MINBAND] / 2, mid + p[MINBAND] / 2
        s[YTOP] = pmax(top, p[TOP])
        s[YBOT] = pmin(bottom, p[BOT])
        up = z > (s[YTOP] + s[YBOT]) / 2
        _go(s, p, s[YTOP] if up else s[YBOT], not up)


@jit
def _begin_from(s, p, bins, kind, z, has_first):  # noqa: ANN001, ANN202
    s[MODE] = M_TRACK
    bins_clear(bins, s, YOYO_LEG)
    _begin(s, p, bins, kind, z, has_first)


@jit
def _start_profile(s, p, bins, t, z):  # noqa: ANN001, ANN202
    s[MODE] = M_PROFILE
    s[TPROFILE] = t
    profile_start(s, p, bins, z, math.nan, math.nan)


@jit
def _yoyo_track(s, p, bins, kind, t, z, y):  # noqa: ANN001, ANN202
    """``_track`` of the yo-yo tracker ``kind``."""
    down = s[DOWN] != 0.0
    if kind == THRESHOLD:
        done, z_bin, g_bin = bins_add(bins, s, p, YOYO_LEG, z, y)
        if done:
            thr_exit = (p[THRBOT] if down else p[THRTOP]) * s[GCUR]
            if g_bin > p[THRTC] * s[GCUR]:
                s[DETECTED] = 1.0
                s[EXIT] = math.nan
            elif s[DETECTED] != 0.0 and g_bin < thr_exit:
                if math.isnan(s[EXIT]):
                    s[EXIT] = z_bin
            elif s[DETECTED] != 0.0:
                s[EXIT] = math.nan
        past_span = not math.isnan(s[EXIT]) and ((z - s[EXIT] if down else s[EXIT] - z) >= p[ZSPAN])
        if past_span or ramp_arrived(s, p, z):  # _turn
            if s[DETECTED] != 0.0:
                s[EST] = leg_peak(bins, p, YOYO_LEG)[0]
            bins_clear(bins, s, YOYO_LEG)
            _go(s, p, p[TOP] if down else p[BOT], not down)
            s[DETECTED] = 0.0
            s[EXIT] = math.nan
        return
    bins_add(bins, s, p, YOYO_LEG, z, y)
    if not ramp_arrived(s, p, z):
        return
    if kind == PEAK:
        s[YTOP], s[YBOT] = _peak_bounds(s, p, bins, YOYO_LEG)
        bins_clear(bins, s, YOYO_LEG)
        _peak_next(s, p, z, not down)
        return
    peak_z, peak_g = leg_peak(bins, p, YOYO_LEG)  # BAND
    bins_clear(bins, s, YOYO_LEG)
    if peak_g > s[MEAN]:
        s[EST] = peak_z
    if not peak_g > s[MEAN] or t - s[TPROFILE] >= p[REPROFILE]:
        _start_profile(s, p, bins, t, z)
        return
    _go(s, p, s[YTOP] if down else s[YBOT], not down)


@jit
def _yoyo_step(s, p, bins, kind, t, z, y):  # noqa: ANN001, ANN202
    """``_YoYoTracker.step``."""
    if s[MODE] == M_PROFILE:
        zref = profile_step(s, p, bins, t, z, y)
        if s[PFDONE] != 0.0:
            peak_z, peak_g = leg_peak(bins, p, PROFILE_LEG)
            s[EST] = peak_z
            if math.isnan(s[GCUR]):
                s[GCUR] = peak_g if peak_g > 0 else math.inf
            _begin_from(s, p, bins, kind, z, True)
        return zref
    _yoyo_track(s, p, bins, kind, t, z, y)
    return ramp_advance(s, p, t)


# -- every built-in tracker ------------------------------------------------------------


@jit
def tracker_reset(s, p, bins, t, z):  # noqa: ANN001, ANN201
    """``reset(t, z)`` of the tracker packed in ``p`` (state ``s``, bin table ``bins``)."""
    kind = int(p[KIND])
    s[OVERFLOW] = 0.0
    s[CUR0], s[CUR1] = math.nan, math.nan
    s[PFDONE], s[PFREC] = 0.0, 0.0
    if kind == NEWTON:
        newton_reset(s, p, t, z)
        s[EST] = s[NEST]
    elif kind == ORACLE:
        ramp_reset(s, p, t, z)
        s[EST] = math.nan
    elif kind == PROFILED or kind == RESCANNING:
        s[SCANR] = p[SRANGE]
        rescan_reset(s, p, bins, t, z)
    else:
        s[EST] = math.nan
        ramp_reset(s, p, t, z)
        bins_clear(bins, s, YOYO_LEG)
        s[GCUR] = p[GREF]
        if kind == BAND or math.isnan(p[GREF]):
            _start_profile(s, p, bins, t, z)
        else:
            _begin_from(s, p, bins, kind, z, False)


@jit
def tracker_step(s, p, bins, t, z, y):  # noqa: ANN001, ANN201
    """``step(t, z, y)`` of the tracker packed in ``p``: the depth reference [m]."""
    kind = int(p[KIND])
    if kind == NEWTON:
        ref = newton_step(s, p, t, z, y)
        s[EST] = s[NEST]
        return ref
    if kind == PROFILED:
        return profiled_step(s, p, bins, t, z, y)
    if kind == RESCANNING:
        return rescan_step(s, p, bins, t, z, y)
    if kind == ORACLE:
        return oracle_step(s, p, bins, t)
    return _yoyo_step(s, p, bins, kind, t, z, y)


@jit
def run_tracker(
    p,
    s,
    bins,
    z0,
    n,
    h,
    dt,
    top,
    bottom,
    y_noise,
    vs,
    es,
    ebuf,
    ep,
    fz0,
    fdz,
    table,
    times,
    ztrue,
    noise,
    stride,
    out,
    acc,
    sensors,
    t_s,
    est_s,
):  # noqa: ANN001, ANN201
    """The closed loop of :func:`ctdkit.trackers.track` for a built-in tracker, compiled.

    Resets the tracker at (0, ``z0``), then for each sample i (time
    t = i·h·``dt``, ``dt`` the plant's step Δt [s]): the tracker's step on
    (t, z, y + ``y_noise[i]``), its reference clipped to [``top``, ``bottom``]
    and ramped linearly from the last reference over the next h steps of
    :func:`ctdkit.esc.plant.simulate`
    (``noise``: the sensor noise of every step).  ``t_s``/``est_s`` receive
    the time and estimate of each sample.  Returns the rows written to ``out``
    (-1 if the vehicle left the bin table: never in practice).
    """
    tracker_reset(s, p, bins, 0.0, z0)
    ns = sensors.shape[1]
    has_noise = noise.shape[0] > 0
    ramp = np.empty(h)
    row, k, i = 0, 0, 0
    while k < n:
        t = i * h * dt
        r = tracker_step(s, p, bins, t, vs[0], acc[Y_NEXT] + y_noise[i])
        if s[OVERFLOW] != 0.0:
            return -1
        t_s[i], est_s[i] = t, s[EST]
        m = min(h, n - k)
        target = pmin(pmax(r, top), bottom)
        r0 = vs[2]
        for j in range(m):
            ramp[j] = ((j + 1.0) / m) * (target - r0) + r0
        first = (-k) % stride
        nz = noise[ns * k : ns * (k + m)] if has_noise else noise
        row += simulate(
            m,
            k * dt,
            ramp[:m],
            2.0,
            vs,
            es,
            ebuf,
            ep,
            fz0,
            fdz,
            table,
            times,
            ztrue,
            nz,
            stride,
            out[:, row:],
            acc,
            first,
            sensors,
        )
        k += m
        i += 1
    return row
