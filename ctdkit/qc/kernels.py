"""Quality control of CTD samples: flags, never deletions (numpy kernel, vertical axis last).

Three tests, one flag convention.  Every test returns a :class:`QCResult` whose
``flags`` is an unsigned bitmask with one bit per reason (0 = good;
``T_prev``, ``Z_prev`` belong to the previous *accepted* sample):

=====  ====================  ====================================================
bit    reason                set by
=====  ====================  ====================================================
1      ``missing``           any test: temperature or depth is NaN/inf
2      ``temperature_jump``  :func:`despike_array`: ``|T − T_prev| > max_dt``
4      ``depth_jump``        :func:`despike_array`: ``|Z − Z_prev| > max_dz``
8      ``gradient``          :func:`despike_array`: ``|dT/dZ| > max_dtdz``
16     ``wild_edit``         :func:`wild_edit_array` (Sea-Bird Wild Edit, two passes)
32     ``median_mad``        :func:`median_mad_array` (running median / MAD)
64     ``stuck_value``       :func:`stuck_value_array` (a sensor stuck, a wire break)
=====  ====================  ====================================================

:func:`flag_attrs` gives the matching CF attributes (``flag_masks``,
``flag_values``, ``flag_meanings``).  The xarray layer
(:func:`ctdkit.despike`, :func:`ctdkit.clean`) stores the bitmask in a
``qc_flag`` variable and derives the cleaned view from it.

The thesis rule (§4.2.1) compares every sample with the previous *accepted*
one, which is sequential; it runs compiled with numba when numba is installed,
and otherwise as the very same Python function (``engine='python'``, or the
environment variable ``CTDKIT_DISABLE_NUMBA=1``), which gives identical flags.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike
from ctdkit._validation import (
    as_float_array,
    check_choice,
    check_positive,
    check_same_shape,
    depth_and_values,
)
from ctdkit.exceptions import ThresholdWarning

__all__ = [
    "FLAG_BITS",
    "Engine",
    "QCResult",
    "decode_flags",
    "despike_array",
    "flag_attrs",
    "median_mad_array",
    "numba_available",
    "stuck_value_array",
    "wild_edit_array",
]

#: Reason -> bit of the ``qc_flag`` bitmask (0 = good).
FLAG_BITS: dict[str, int] = {
    "missing": 1,
    "temperature_jump": 2,
    "depth_jump": 4,
    "gradient": 8,
    "wild_edit": 16,
    "median_mad": 32,
    "stuck_value": 64,
}
FLAG_DTYPE = np.uint8
Engine = Literal["auto", "numba", "python"]
_ENGINES = ("auto", "numba", "python")
#: Consistency constant of the MAD for normally distributed data.
MAD_SCALE = 1.4826

_MISSING = FLAG_BITS["missing"]
_T_JUMP = FLAG_BITS["temperature_jump"]
_Z_JUMP = FLAG_BITS["depth_jump"]
_GRAD = FLAG_BITS["gradient"]


@dataclass(frozen=True)
class QCResult:
    """Flags of one QC test.

    Attributes
    ----------
    flags : numpy.ndarray of uint8
        Bitmask per sample, same shape as the input (see :data:`FLAG_BITS`); 0 = good.
    tests : tuple of str
        The reasons this test can set (``missing`` is always among them).
    """

    flags: np.ndarray
    tests: tuple[str, ...]

    @property
    def good(self) -> np.ndarray:
        """Boolean mask of the samples no reason flagged."""
        return self.flags == 0

    @property
    def n_samples(self) -> int:
        """Number of samples tested."""
        return int(self.flags.size)

    @property
    def n_flagged(self) -> int:
        """Number of samples with at least one flag."""
        return int(np.count_nonzero(self.flags))

    @property
    def counts(self) -> dict[str, int]:
        """Number of samples flagged for each reason of :attr:`tests` (a sample can count twice)."""
        return {r: int(np.count_nonzero(self.flags & FLAG_BITS[r])) for r in self.tests}

    def masked(self, values: ArrayLike) -> np.ndarray:
        """``values`` with every flagged sample replaced by NaN (the cleaned view)."""
        v = as_float_array(values, "values")
        check_same_shape(values=v, flags=self.flags)
        return np.where(self.good, v, np.nan)


def flag_attrs(reasons: tuple[str, ...] | None = None) -> dict[str, object]:
    """CF attributes of a ``qc_flag`` bitmask variable.

    Parameters
    ----------
    reasons : tuple of str, optional
        Reasons to describe; default all of :data:`FLAG_BITS`.

    Returns
    -------
    dict
        ``long_name``, ``flag_masks``, ``flag_values`` (equal to the masks: each
        bit is an independent boolean, CF §3.5), ``flag_meanings`` and a ``comment``.

    Examples
    --------
    >>> flag_attrs()["flag_meanings"].split()[:3]
    ['missing', 'temperature_jump', 'depth_jump']
    """
    reasons = tuple(FLAG_BITS) if reasons is None else reasons
    masks = np.array([FLAG_BITS[r] for r in reasons], dtype=FLAG_DTYPE)
    return {
        "long_name": "ctdkit quality-control flags (bitmask)",
        "flag_masks": masks,
        "flag_values": masks.copy(),
        "flag_meanings": " ".join(reasons),
        "comment": "0 = good; each set bit is one reason the sample is suspect. "
        "No sample is removed: mask flagged samples to get the cleaned view.",
    }


def decode_flags(flags: ArrayLike) -> dict[str, np.ndarray]:
    """Split a bitmask into one boolean array per reason.

    Examples
    --------
    >>> d = decode_flags([0, 2, 10])
    >>> d["temperature_jump"].tolist(), d["gradient"].tolist()
    ([False, True, True], [False, False, True])
    """
    f = np.asarray(flags).astype(np.int64)
    return {r: (f & b) != 0 for r, b in FLAG_BITS.items()}


def numba_available() -> bool:
    """True when the compiled (numba) engine can be used."""
    return _despike_rows_numba is not None


def _despike_rows(t, z, max_dt, max_dz, max_dtdz, max_run, flags):  # noqa: ANN001
    """The thesis rule over rows of ``t``/``z`` (2-D, C order); writes ``flags`` in place.

    This one function is both the compiled engine (``numba.njit``) and the
    pure-Python fallback, so the two cannot disagree.
    """
    rows, n = t.shape
    for r in range(rows):
        have_ref = False
        t_ref = 0.0
        z_ref = 0.0
        run = 0
        for i in range(n):
            ti = t[r, i]
            zi = z[r, i]
            if not (math.isfinite(ti) and math.isfinite(zi)):
                flags[r, i] = _MISSING
                continue
            if not have_ref or (max_run > 0 and run >= max_run):
                have_ref = True  # first finite sample, or a re-anchor after max_run rejections
                t_ref = ti
                z_ref = zi
                run = 0
                continue
            d_t = ti - t_ref
            d_z = zi - z_ref
            f = 0
            if abs(d_t) > max_dt:
                f |= _T_JUMP
            if abs(d_z) > max_dz:
                f |= _Z_JUMP
            if d_z != 0.0:
                if abs(d_t / d_z) > max_dtdz:
                    f |= _GRAD
            elif d_t != 0.0:  # a temperature change at the same depth: infinite gradient
                f |= _GRAD
            if f:
                flags[r, i] = f
                run += 1
            else:
                t_ref = ti
                z_ref = zi
                run = 0


_despike_rows_python = _despike_rows
_despike_rows_numba = njit(_despike_rows)


def _threshold(value: float | None, name: str) -> float:
    return math.inf if value is None else check_positive(value, name)


def despike_array(
    temperature: ArrayLike,
    depth: ArrayLike,
    *,
    max_dt: float | None = 0.5,
    max_dz: float | None = 0.5,
    max_dtdz: float | None = 2.0,
    max_run: int | None = None,
    engine: Engine = "auto",
) -> QCResult:
    """Flag spikes with the thesis rule: jumps from the previous *accepted* sample.

    Parameters
    ----------
    temperature : array_like
        Temperature [°C], shape ``(..., n)`` in sample (time) order.
    depth : array_like
        Depth [m, positive down], broadcastable to ``temperature``.
    max_dt : float or None, default 0.5
        Largest accepted temperature jump [°C]; None disables the test.
    max_dz : float or None, default 0.5
        Largest accepted depth jump [m]; None disables the test.  The thesis
        value presumes its 0.15 m sample spacing: for data sampled more coarsely
        (e.g. 1 m bins) pass a larger step or None.
    max_dtdz : float or None, default 2.0
        Largest accepted ``|dT/dZ|`` to the previous accepted sample [°C/m]; None
        disables the test.
    max_run : int, optional
        After this many consecutive rejections, accept the next finite sample as
        the new reference.  Default None: never (the thesis rule), so a garbage
        first sample or a long gap can reject the rest of the cast — visible in
        the counts, never silent.
    engine : {'auto', 'numba', 'python'}, default 'auto'
        ``'auto'`` uses numba when installed (and ``CTDKIT_DISABLE_NUMBA`` is
        unset).  Both engines run the same code and give identical flags.

    Returns
    -------
    QCResult
        Flags with reasons ``missing``, ``temperature_jump``, ``depth_jump``, ``gradient``.

    Raises
    ------
    ValueError
        For non-positive thresholds, an unknown engine, or ``engine='numba'``
        without numba.

    Notes
    -----
    Thesis §4.2.1: "It is considered an error when the following temperature
    measured is higher or smaller 0.5 °C than previous, or the depth measures is
    also greater or lesser than 0.5 m.  A gradient value of […] dT/dZ is
    considered an error when the absolute value is greater than 2."  The first
    finite sample of each cast is the first reference; a flagged sample never
    becomes the reference; NaN samples are flagged ``missing`` and skipped.
    A temperature change at an unchanged depth is an infinite gradient.

    Examples
    --------
    >>> z = [0.0, 0.15, 0.30, 0.45, 0.60]
    >>> r = despike_array([20.0, 20.0, 25.0, 19.9, 19.9], z)
    >>> r.flags.tolist(), r.counts["temperature_jump"]
    ([0, 0, 10, 0, 0], 1)
    """
    check_choice(engine, "engine", _ENGINES)
    z, t = depth_and_values(depth, temperature, min_size=1)
    thresholds = (
        _threshold(max_dt, "max_dt"),
        _threshold(max_dz, "max_dz"),
        _threshold(max_dtdz, "max_dtdz"),
    )
    if max_run is not None and (
        isinstance(max_run, bool) or int(check_positive(max_run, "max_run")) != max_run
    ):
        raise ValueError(f"max_run must be a positive integer [samples]; found {max_run!r}")
    run = 0 if max_run is None else int(max_run)
    _warn_coarse_sampling(z, max_dz)
    if engine == "numba" and _despike_rows_numba is None:
        raise ValueError(
            "engine='numba' needs numba, which is not installed or is disabled by "
            "CTDKIT_DISABLE_NUMBA; use engine='python' or 'auto'"
        )
    kernel = _despike_rows_python if engine == "python" else _despike_rows_numba
    kernel = kernel or _despike_rows_python
    shape = t.shape
    n = shape[-1] if shape else 1
    t2 = np.ascontiguousarray(t.reshape(-1, n))
    z2 = np.ascontiguousarray(z.reshape(-1, n))
    flags = np.zeros(t2.shape, dtype=FLAG_DTYPE)
    with np.errstate(over="ignore"):  # python engine: |dT/dz| over a tiny step is inf
        kernel(t2, z2, *thresholds, run, flags)
    return QCResult(flags.reshape(shape), ("missing", "temperature_jump", "depth_jump", "gradient"))


def _warn_coarse_sampling(z: np.ndarray, max_dz: float | None) -> None:
    """Warn when the typical depth step exceeds ``max_dz``: the rule would flag most samples."""
    if max_dz is None or z.shape[-1] < 3:
        return
    # the typical step: the median of at most ~100 000 evenly spaced steps says the same
    # as all of them (a 10 M-sample record took 0.2 s here, half the thesis rule's time)
    flat = np.reshape(z, (-1, z.shape[-1]))
    stride = max(1, flat.size // 100_000)
    steps = np.abs(np.diff(flat, axis=-1)).ravel()[::stride]
    with np.errstate(invalid="ignore"):
        step = np.nanmedian(steps) if np.isfinite(steps).any() else np.nan
    if np.isfinite(step) and step > max_dz:
        warnings.warn(
            f"the median depth step {step:.3g} m exceeds max_dz={max_dz} m, so the depth-jump "
            "rule flags most samples: the thesis thresholds suit raw data sampled every ~0.15 m; "
            "for binned or coarse casts pass max_dz=None (or a larger step)",
            ThresholdWarning,
            stacklevel=3,
        )


def _missing(values: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(values), 0, _MISSING).astype(FLAG_DTYPE)


def _mean_std(b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NaN-aware mean and standard deviation (ddof=0) along the last axis, keepdims."""
    ok = np.isfinite(b)
    cnt = ok.sum(axis=-1, keepdims=True)
    x = np.where(ok, b, 0.0)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mean = (x / np.maximum(cnt, 1)).sum(axis=-1, keepdims=True)
        mean = np.where(cnt > 0, mean, np.nan)
        d = np.where(ok, b - mean, 0.0)
        scale = np.abs(d).max(axis=-1, keepdims=True)  # scaled sum of squares: no overflow
        ratio = np.where(scale > 0, d / np.where(scale > 0, scale, 1.0), 0.0)
        std = scale * np.sqrt((ratio**2).sum(axis=-1, keepdims=True) / cnt)
    return mean, std


def wild_edit_array(
    values: ArrayLike,
    *,
    n1: float = 2.0,
    n2: float = 20.0,
    block: int = 100,
    keep: float = 0.0,
) -> QCResult:
    """Flag outliers with Sea-Bird's two-pass Wild Edit over blocks of samples.

    Parameters
    ----------
    values : array_like
        Samples in time order, shape ``(..., n)`` (e.g. temperature [°C]).
    n1 : float, default 2.0
        Pass 1: samples farther than ``n1`` standard deviations from the block
        mean are left out of the block statistics.
    n2 : float, default 20.0
        Pass 2: with mean and standard deviation recomputed without them, samples
        farther than ``n2`` standard deviations are flagged ``wild_edit``.
    block : int, default 100
        Samples per block (consecutive, non-overlapping; the last block may be shorter).
    keep : float, default 0.0
        Never flag a sample within ``keep`` of the block mean (Sea-Bird's "keep
        data within this distance of the mean"), in the units of ``values``.

    Returns
    -------
    QCResult
        Flags with reasons ``missing`` and ``wild_edit``.

    Notes
    -----
    Sea-Bird SBE Data Processing manual, module *Wild Edit*; python-ctd's
    ``despike`` follows the same two passes with a rolling window.  NaNs are
    left out of the statistics and flagged ``missing``.

    Examples
    --------
    >>> import numpy as np
    >>> x = 10 + 0.01 * np.sin(np.arange(200.0))
    >>> x[50] = 15.0
    >>> np.flatnonzero(wild_edit_array(x).flags).tolist()
    [50]
    """
    v = as_float_array(values, "values", min_size=1)
    n1 = check_positive(n1, "n1")
    n2 = check_positive(n2, "n2")
    keep = check_positive(keep, "keep", allow_zero=True)
    if int(block) != block or block < 2:
        raise ValueError(f"block must be an integer >= 2 [samples]; found {block!r}")
    block = int(block)
    n = v.shape[-1]
    nb = -(-n // block)
    pad = [(0, 0)] * (v.ndim - 1) + [(0, nb * block - n)]
    b = np.pad(v, pad, constant_values=np.nan).reshape(*v.shape[:-1], nb, block)
    mean, std = _mean_std(b)
    with np.errstate(invalid="ignore"):
        out1 = np.abs(b - mean) > np.maximum(n1 * std, keep)
    mean, std = _mean_std(np.where(out1, np.nan, b))
    with np.errstate(invalid="ignore"):
        out2 = np.abs(b - mean) > np.maximum(n2 * std, keep)
    wild = out2.reshape(*v.shape[:-1], nb * block)[..., :n]
    flags = _missing(v) | np.where(wild, FLAG_BITS["wild_edit"], 0).astype(FLAG_DTYPE)
    return QCResult(flags, ("missing", "wild_edit"))


def _nanmedian(x: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN slices give NaN
        return np.nanmedian(x, axis=axis, keepdims=keepdims)


def _end_extension(v: np.ndarray, half: int, window: int) -> np.ndarray:
    """``half`` values after the end of ``v``: the robust line through its last ``window`` samples.

    Slope = median of the last first differences, level = median of the samples
    minus that trend, so a linear trend continues exactly and a spike in the
    last sample (which odd reflection would use as the pivot) has no weight.
    """
    tail = v[..., -window:]
    k = np.arange(tail.shape[-1], dtype=np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        slope = _nanmedian(np.diff(tail, axis=-1), keepdims=True) if tail.shape[-1] > 1 else None
        if slope is None:
            slope = np.zeros((*tail.shape[:-1], 1))
        slope = np.where(np.isfinite(slope), slope, 0.0)
        level = _nanmedian(tail - slope * k, keepdims=True)
        return level + slope * (k[-1] + np.arange(1, half + 1, dtype=np.float64))


def median_mad_array(
    values: ArrayLike,
    *,
    window: int = 7,
    n_mad: float = 10.0,
    min_residual: float = 0.05,
) -> QCResult:
    """Flag samples far from a running median, in units of the residuals' MAD.

    Parameters
    ----------
    values : array_like
        Samples in time order, shape ``(..., n)`` (e.g. temperature [°C]).
    window : int, default 7
        Running-median window [samples], odd, ≥ 3.  At the ends the series is
        extended by point reflection, so a linear trend has zero residual there.
    n_mad : float, default 10.0
        Threshold in robust standard deviations ``1.4826·MAD`` of the residuals
        (one scale per cast).
    min_residual : float, default 0.05
        Residuals up to this size are never flagged (units of ``values``; 0.05 °C
        for temperature).

    Returns
    -------
    QCResult
        Flags with reasons ``missing`` and ``median_mad``.

    Notes
    -----
    Residual ``r = x − median_window(x)``; flagged when
    ``|r| > max(min_residual, n_mad · 1.4826 · median(|r − median(r)|))`` — the
    rule used to count spikes in the shared data manifest.  NaN-aware.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(20.0, 18.0, 50)
    >>> x[[10, 30]] += [2.0, -1.0]
    >>> np.flatnonzero(median_mad_array(x).flags).tolist()
    [10, 30]
    """
    v = as_float_array(values, "values", min_size=1)
    if int(window) != window or window < 3 or window % 2 == 0:
        raise ValueError(f"window must be an odd integer >= 3 [samples]; found {window!r}")
    window = int(window)
    n_mad = check_positive(n_mad, "n_mad")
    min_residual = check_positive(min_residual, "min_residual", allow_zero=True)
    half = window // 2
    padded = np.concatenate(
        [_end_extension(v[..., ::-1], half, window)[..., ::-1], v, _end_extension(v, half, window)],
        axis=-1,
    )
    med = _nanmedian(np.lib.stride_tricks.sliding_window_view(padded, window, axis=-1))
    r = v - med
    scale = MAD_SCALE * _nanmedian(np.abs(r - _nanmedian(r, keepdims=True)), keepdims=True)
    with np.errstate(invalid="ignore"):
        out = np.abs(r) > np.maximum(min_residual, n_mad * scale)
    flags = _missing(v) | np.where(out, FLAG_BITS["median_mad"], 0).astype(FLAG_DTYPE)
    return QCResult(flags, ("missing", "median_mad"))


def stuck_value_array(
    values: ArrayLike,
    depth: ArrayLike | None = None,
    *,
    min_run: int = 10,
    min_span: float = 5.0,
    trailing: bool = True,
    max_step: float = 0.5,
) -> QCResult:
    """Flag runs of identical values: a stuck sensor or a broken XBT wire.

    Parameters
    ----------
    values : array_like
        Samples in time order, shape ``(..., n)`` (e.g. temperature [°C]).
    depth : array_like, optional
        Depth of the samples [m], broadcastable to ``values``.
    min_run : int, default 10
        Fewest consecutive samples with exactly the same value that are flagged.
    min_span : float, default 5.0
        With ``depth``: the run must also cover this depth range [m] — water
        does not keep a temperature to the last digit over metres while the
        instrument moves through it, a dead sensor does.
    trailing : bool, default True
        Flag only the run that ends the record (a sensor that died, a wire that
        broke).  A well-mixed layer read at 0.01 °C resolution (an XBT) can
        repeat one value over tens of metres, so runs inside the record are
        only flagged with ``trailing=False``.
    max_step : float, default 0.5
        With ``trailing``: the samples that lead into the final run by steps
        larger than this (the thesis spike threshold, 0.5 °C) are flagged too —
        the reading of a wire as it breaks.

    Returns
    -------
    QCResult
        Flags with reasons ``missing`` and ``stuck_value``.

    Notes
    -----
    The Argo real-time "stuck value" test and the IOOS QARTOD "flat line" test
    use the same idea.  A Sippican XBT whose wire breaks reports a constant
    temperature (and resistance) from the break to the end of the record;
    :func:`ctdkit.io.read_edf` applies this test to every file it reads.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 30.0)
    >>> t = np.where(z < 20, 20 - 0.1 * z, -2.53)
    >>> np.flatnonzero(stuck_value_array(t, z).flags).tolist()[:3]
    [20, 21, 22]
    """
    v = as_float_array(values, "values", min_size=1)
    if int(min_run) != min_run or min_run < 2:
        raise ValueError(f"min_run must be an integer >= 2 [samples]; found {min_run!r}")
    min_span = check_positive(min_span, "min_span", allow_zero=True)
    max_step = check_positive(max_step, "max_step")
    z = None if depth is None else np.broadcast_to(as_float_array(depth, "depth"), v.shape)
    flat = v.reshape(-1, v.shape[-1])
    rows, n = flat.shape
    same = np.zeros(flat.shape, dtype=bool)
    same[:, 1:] = (flat[:, 1:] == flat[:, :-1]) & np.isfinite(flat[:, 1:])
    start = ~same  # a new run starts at every sample not equal to the one before
    run = np.cumsum(start.ravel()) - 1  # run id of every sample, rows never share a run
    length = np.bincount(run)
    stuck = length[run] >= int(min_run)
    if z is not None and min_span > 0:
        first = np.flatnonzero(start.ravel())
        zf = z.reshape(-1)
        with np.errstate(invalid="ignore"):
            span = np.fmax.reduceat(zf, first) - np.fmin.reduceat(zf, first)
        stuck &= span[run] >= min_span
    stuck = stuck.reshape(rows, n)
    if trailing:
        # only the run holding the last finite sample of each row ...
        fin = np.isfinite(flat)
        last = np.where(fin.any(-1), n - 1 - np.argmax(fin[:, ::-1], axis=-1), 0)
        runs = run.reshape(rows, n)
        stuck &= runs == runs[np.arange(rows), last][:, None]
        # ... and the samples that lead into it by large steps (the wire breaking)
        for r in np.flatnonzero(stuck.any(-1)):
            k = int(np.argmax(stuck[r]))
            while k >= 2 and abs(flat[r, k - 1] - flat[r, k - 2]) > max_step:
                k -= 1
                stuck[r, k] = True
    out = stuck.reshape(v.shape)
    flags = _missing(v) | np.where(out, FLAG_BITS["stuck_value"], 0).astype(FLAG_DTYPE)
    return QCResult(flags, ("missing", "stuck_value"))
