"""IOOS QARTOD temperature/salinity tests (through ``ioos_qc``) with flags other tools read.

:func:`qartod` runs the QARTOD T/S tests that apply to a CTD cast — gross
range, spike, rate of change, flat line and, where salinity is present,
density inversion — with ctdkit's default limits per instrument class
(:data:`INSTRUMENT_LIMITS`), and writes, next to ctdkit's ``qc_flag``
bitmask, one variable per test ``<variable>_qartod_<test>`` and the aggregate
``<variable>_qartod_flag`` in QARTOD's scale (1 pass, 2 not evaluated,
3 suspect, 4 fail, 9 missing) with CF ``flag_values``/``flag_meanings``.
:func:`ctdkit.apply_flags` leaves out samples whose aggregate is 3 or 4.

On a raw cast the tests along the samples (spike, rate of change, flat line)
run over the samples that :func:`ctdkit.prepare` did not mark bad (in air,
pressure glitches), in time order; density inversion over the prepared down
leg.  Samples outside are "not evaluated" (2) for those tests.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from ctdkit._validation import check_choice
from ctdkit.profile import add_history, profile_arrays
from ctdkit.qc import rules as _rules
from ctdkit.qc.prepare import is_raw_cast, sample_seconds
from ctdkit.qc.rules import FLAG_SCHEMES, PREPARE_BAD, PREPARE_FLAG, scheme_flag_name

__all__ = [
    "FLAG_SCHEMES",
    "INSTRUMENT_LIMITS",
    "QARTOD_TESTS",
    "flag_report",
    "instrument_class",
    "potential_density",
    "qartod",
    "scheme_flag_name",
    "store_scheme_flags",
]

#: Tests run by :func:`qartod`, in order.
QARTOD_TESTS = ("gross_range", "spike", "rate_of_change", "flat_line", "density_inversion")

#: ctdkit's default QARTOD limits per instrument class.  Temperature in °C,
#: salinity in PSS-78; ``gross_fail`` is the sensor's range (manufacturer),
#: ``gross_suspect`` the range of natural waters; ``spike`` (suspect, fail) is
#: QARTOD's spike test in its "differential" form (a reversal of at least this
#: size on both sides); ``rate`` the largest change per second (suspect, fail);
#: ``flat`` the seconds of exactly repeated values (suspect, fail).
INSTRUMENT_LIMITS: dict[str, dict[str, Any]] = {
    # SBE 3/SBE 4 (SBE 9/911), SBE 19/19plus, SBE 25: −5…35 °C, 0…7 S/m
    "ctd": {
        "gross_fail": (-5.0, 35.0),
        "gross_suspect": (-2.5, 33.0),
        "salinity_fail": (0.0, 42.0),
        "salinity_suspect": (2.0, 41.0),
        "spike": (1.0, 2.0),
        "salinity_spike": (0.3, 1.0),
        "rate": (10.0, 50.0),
        "flat": (10.0, 30.0),
        "density": (-0.03, -0.1),
    },
    # Argo floats (SBE 41): Argo QC manual test 6 global range −2.5…40 °C
    "argo": {
        "gross_fail": (-2.5, 40.0),
        "gross_suspect": (-2.5, 35.0),
        "salinity_fail": (2.0, 41.0),
        "salinity_suspect": (2.0, 41.0),
        "spike": (2.0, 6.0),
        "salinity_spike": (0.3, 0.9),
        "rate": None,
        "flat": None,
        "density": (-0.03, -0.1),
    },
    # lake thermistor chains: natural fresh water stays within −0.5…35 °C
    "thermistor": {
        "gross_fail": (-5.0, 40.0),
        "gross_suspect": (-0.5, 35.0),
        "salinity_fail": (0.0, 42.0),
        "salinity_suspect": (0.0, 41.0),
        "spike": (1.0, 2.0),
        "salinity_spike": (0.3, 1.0),
        "rate": None,
        "flat": None,
        "density": None,
    },
    # Sippican XBT: −2…35 °C
    "xbt": {
        "gross_fail": (-2.5, 36.0),
        "gross_suspect": (-2.0, 35.0),
        "salinity_fail": (0.0, 42.0),
        "salinity_suspect": (2.0, 41.0),
        "spike": (1.0, 2.0),
        "salinity_spike": (0.3, 1.0),
        "rate": None,
        "flat": (5.0, 10.0),
        "density": None,
    },
}
INSTRUMENT_LIMITS["glider"] = {**INSTRUMENT_LIMITS["ctd"], "rate": None}


def instrument_class(ds: xr.Dataset) -> str:
    """Instrument class of :data:`INSTRUMENT_LIMITS` from ``attrs['instrument']`` (else ``'ctd'``).

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[2.0, 1.0])
    >>> ds.attrs["instrument"] = "thermistor chain"
    >>> instrument_class(ds)
    'thermistor'
    """
    text = " ".join(str(ds.attrs.get(k, "")) for k in ("instrument", "platform_type", "source"))
    text = text.lower()
    for key, words in (
        ("argo", ("argo", "float", "apex", "arvor", "navis", "provor")),
        ("thermistor", ("thermistor", "chain", "hobo", "rbrsolo")),
        ("xbt", ("xbt", "sippican")),
        ("glider", ("glider", "seaglider", "slocum", "seaexplorer")),
    ):
        if any(w in text for w in words):
            return key
    return "ctd"


def store_scheme_flags(
    ds: xr.Dataset,
    variable: str,
    scheme: str,
    tests: dict[str, np.ndarray],
    dims: tuple,
    call: str,
) -> xr.Dataset:
    """Write QARTOD-scale flags: one variable per test and the aggregate; counts in ``history``.

    Parameters
    ----------
    ds : xarray.Dataset
        The profile.
    variable : str
        The tested variable.
    scheme : {'qartod', 'argo', 'chain'}
        Name of the family of tests (part of the variable names).
    tests : dict of str to numpy.ndarray
        Flags (1, 2, 3, 4, 9) of each test, shape of ``variable``.
    dims : tuple of str
        Dimensions of ``variable``.
    call : str
        Text for the ``history`` line.

    Returns
    -------
    xarray.Dataset
        A copy with the flag variables, linked from ``variable``'s ``ancillary_variables``.
    """
    check_choice(scheme, "scheme", FLAG_SCHEMES)
    out = ds.copy()
    names = []
    for test, flags in tests.items():
        name = scheme_flag_name(variable, scheme, test)
        attrs = _rules.qartod_flag_attrs(f"{scheme} {test.replace('_', ' ')} test of {variable}")
        out[name] = (dims, np.asarray(flags, dtype=np.uint8), attrs)
        names.append(name)
    agg = scheme_flag_name(variable, scheme)
    attrs = _rules.qartod_flag_attrs(f"{scheme} aggregate flag of {variable}")
    attrs["standard_name"] = "aggregate_quality_flag"
    out[agg] = (dims, _rules.aggregate_flags(list(tests.values())), attrs)
    names.append(agg)
    old = str(ds[variable].attrs.get("ancillary_variables", "")).split()
    out[variable] = ds[variable].copy()
    out[variable].attrs = {
        **ds[variable].attrs,
        "ancillary_variables": " ".join(dict.fromkeys([*old, *names])),
    }
    f = out[agg].values
    counts = ", ".join(
        f"{k}={int(np.count_nonzero(f == v))}" for k, v in _rules.QARTOD_FLAGS.items()
    )
    return add_history(out, f"{call} on {variable}: aggregate {counts}")


def _is_salinity(variable: str) -> bool:
    return variable.startswith(("salinity", "psal", "sal"))


def potential_density(
    ds: xr.Dataset, pressure: np.ndarray, variable: str = "temperature"
) -> np.ndarray | None:
    """Potential density anomaly σθ [kg/m³] from ``salinity`` and ``temperature`` (TEOS-10, gsw).

    Parameters
    ----------
    ds : xarray.Dataset
        Profile with ``temperature`` [°C] and ``salinity`` [PSS-78].
    pressure : numpy.ndarray
        Sea pressure [dbar], shape of ``temperature``.
    variable : str, default 'temperature'
        The tested variable: its sensor pair is used (``temperature_2`` with
        ``salinity_2`` when present, so a failed primary sensor does not flag
        the secondary's density).

    Returns
    -------
    numpy.ndarray or None
        σθ = ρ(SA, CT, 0) − 1000 (``gsw.sigma0``); None without salinity.
    """
    suffix = variable.split("_", 1)[1] if "_" in variable else ""
    pair = [f"{base}_{suffix}" if suffix else base for base in ("temperature", "salinity")]
    tname, sname = (
        p if p in ds.variables else base
        for p, base in zip(pair, ("temperature", "salinity"), strict=True)
    )
    if sname not in ds.variables or tname not in ds.variables:
        return None
    import gsw

    sp = np.asarray(ds[sname].broadcast_like(ds[tname]).values, dtype=np.float64)
    t = np.asarray(ds[tname].values, dtype=np.float64)
    lon = float(ds.attrs.get("longitude", 0.0) or 0.0)
    lat = float(ds.attrs.get("latitude", 0.0) or 0.0)
    with np.errstate(invalid="ignore"):
        sa = gsw.SA_from_SP(sp, pressure, lon, lat)
        return np.asarray(gsw.sigma0(sa, gsw.CT_from_t(sa, t, pressure)), dtype=np.float64)


def _evaluated_subset(ds: xr.Dataset, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Samples the along-record tests see, and the prepared down leg (all if not prepared)."""
    if PREPARE_FLAG in ds.variables:
        f = np.asarray(ds[PREPARE_FLAG].values).astype(np.int64)
        return (f & PREPARE_BAD) == 0, f == 0
    every = np.ones(n, dtype=bool)
    return every, every


def _run_on(mask: np.ndarray, n: int, fn: Any) -> np.ndarray:
    out = np.full(n, _rules.NOT_EVALUATED, dtype=np.uint8)
    idx = np.flatnonzero(mask)
    if idx.size >= 3:
        out[idx] = np.asarray(fn(idx), dtype=np.uint8)
    return out


def qartod(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    instrument: str | None = None,
    tests: Sequence[str] | None = None,
    limits: dict[str, Any] | None = None,
) -> xr.Dataset:
    """Run the IOOS QARTOD T/S tests (``ioos_qc``) on a cast; write QARTOD-scale flags.

    Parameters
    ----------
    ds : xarray.Dataset
        One cast (raw, best after :func:`ctdkit.prepare`, or binned) or a stack of casts.
    variable : str, default 'temperature'
        Temperature (``temperature``, ``temperature_2``) or salinity (``salinity``).
    instrument : str, optional
        A key of :data:`INSTRUMENT_LIMITS`; default from :func:`instrument_class`.
    tests : sequence of str, optional
        Subset of :data:`QARTOD_TESTS` (default all that apply: rate of change and
        flat line need sample times, density inversion needs salinity).
    limits : dict, optional
        Overrides of the instrument's limits (same keys as :data:`INSTRUMENT_LIMITS`).

    Returns
    -------
    xarray.Dataset
        A copy with ``<variable>_qartod_<test>`` per test and the aggregate
        ``<variable>_qartod_flag`` (:func:`store_scheme_flags`).

    Notes
    -----
    IOOS (2020) *Manual for Real-Time Quality Control of In-situ Temperature
    and Salinity Data*, v2.1: tests 9 gross range, 10 climatology (not run),
    11 spike, 12 rate of change, 13 flat line, 16 density inversion; computed
    by ``ioos_qc.qartod``.  The spike test uses ioos_qc's "differential" form
    (flags a reversal, never the corner of a sharp thermocline); its limits
    were chosen so that the clean casts of ctdkit's real-data set have < 2 %
    of their samples flagged (see ``tests/test_qc_field.py``).

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.arange(0.0, 50.0)
    >>> t = 20 - 0.2 * z
    >>> t[10] += 3.0
    >>> out = qartod(ctdkit.make_profile(depth=z, temperature=t))
    >>> np.flatnonzero(out["temperature_qartod_flag"].values >= 3).tolist()
    [10]
    """
    from ioos_qc import qartod as q

    klass = instrument or instrument_class(ds)
    check_choice(klass, "instrument", tuple(INSTRUMENT_LIMITS))
    lim = {**INSTRUMENT_LIMITS[klass], **(limits or {})}
    chosen = tuple(QARTOD_TESTS if tests is None else tests)
    for t in chosen:
        check_choice(t, "test", QARTOD_TESTS)
    values, depth, dims = profile_arrays(ds, variable)
    salt = _is_salinity(variable)
    raw = is_raw_cast(ds)
    seconds = sample_seconds(ds) if raw else None
    if not raw and "time" in ds.variables and ds["time"].dims == dims[-1:]:
        tt = ds["time"].values
        if np.issubdtype(tt.dtype, np.datetime64):
            seconds = np.asarray((tt - tt[0]) / np.timedelta64(1, "s"), dtype=np.float64)
    pressure = (
        np.asarray(ds["pressure"].broadcast_like(ds[variable]).values, dtype=np.float64)
        if "pressure" in ds.variables
        else depth
    )
    sigma = potential_density(ds, pressure, variable) if "density_inversion" in chosen else None
    # ioos_qc 3.0 truncates time steps to whole seconds: pass time in sampling
    # intervals ("ticks") and scale the limits, so 4 Hz and 24 Hz casts are tested
    ticks, dt = None, 1.0
    if seconds is not None and np.isfinite(seconds).all() and seconds.size > 2:
        dt = float(np.median(np.diff(seconds)))
        if dt > 0:
            ticks = np.round(seconds / dt)
    rows_v = values.reshape(-1, values.shape[-1])
    rows_z = pressure.reshape(rows_v.shape)
    rows_s = None if sigma is None else sigma.reshape(rows_v.shape)
    n = rows_v.shape[-1]
    along, down = _evaluated_subset(ds, n) if raw else (np.ones(n, bool), np.ones(n, bool))
    span = lim["salinity_fail" if salt else "gross_fail"]
    suspect = lim["salinity_suspect" if salt else "gross_suspect"]
    spike = lim["salinity_spike" if salt else "spike"]
    out: dict[str, list[np.ndarray]] = {t: [] for t in chosen}
    skipped: set[str] = set()
    for r in range(rows_v.shape[0]):
        v = rows_v[r]
        ok = along & np.isfinite(v)
        for test in chosen:
            if test == "gross_range":
                f = q.gross_range_test(v, fail_span=span, suspect_span=suspect)
            elif test == "spike":
                f = _run_on(
                    ok,
                    n,
                    lambda i, v=v: q.spike_test(
                        v[i],
                        suspect_threshold=spike[0],
                        fail_threshold=spike[1],
                        method="differential",
                    ),
                )
            elif test == "rate_of_change" and ticks is not None and lim["rate"]:
                rate = lim["rate"]
                f = _run_on(
                    ok,
                    n,
                    lambda i, v=v, rate=rate: q.rate_of_change_test(
                        v[i], ticks[i], threshold=rate[0] * dt, fail_threshold=rate[1] * dt
                    ),
                )
            elif test == "flat_line" and ticks is not None and lim["flat"]:
                flat = lim["flat"]
                f = _run_on(
                    ok,
                    n,
                    lambda i, v=v, flat=flat: q.flat_line_test(
                        v[i],
                        ticks[i],
                        suspect_threshold=max(2, round(flat[0] / dt)),
                        fail_threshold=max(3, round(flat[1] / dt)),
                        tolerance=1e-9,
                    ),
                )
            elif test == "density_inversion" and rows_s is not None and lim["density"]:
                sig, zz, dens = rows_s[r], rows_z[r], lim["density"]
                use = down & np.isfinite(sig) & np.isfinite(zz)
                f = _run_on(
                    use,
                    n,
                    lambda i, sig=sig, zz=zz, dens=dens: q.density_inversion_test(
                        sig[i], zz[i], suspect_threshold=dens[0], fail_threshold=dens[1]
                    ),
                )
            else:
                skipped.add(test)
                f = np.full(n, _rules.NOT_EVALUATED, dtype=np.uint8)
            f = np.asarray(np.ma.filled(f, _rules.MISSING), dtype=np.uint8)
            f[~np.isfinite(v)] = _rules.MISSING
            out[test].append(f)
    flags = {t: np.stack(fs).reshape(values.shape) for t, fs in out.items()}
    note = f"; not evaluated: {', '.join(sorted(skipped))}" if skipped else ""
    return store_scheme_flags(ds, variable, "qartod", flags, dims, f"qartod({klass}){note}")


def flag_report(ds: xr.Dataset, variable: str = "temperature") -> dict[str, Any]:
    """Counts over every flag system of ``variable``: what an analysis leaves out, and why.

    Returns
    -------
    dict
        ``n_samples``; ``n_flagged`` (bad: ``qc_flag`` set, in air, pressure
        glitch, or a QARTOD-scale aggregate 3/4); ``n_unused`` (good water that is
        not the down profile: soak, loops, up leg); ``n_used``; ``flags`` = {reason:
        count} with ``qc_flag`` reasons, ``prepare_flag`` reasons and
        ``<scheme>_<test>`` = samples suspect or failed by each test.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.arange(0.0, 30.0)
    >>> t = 20 - 0.2 * z
    >>> t[10] += 3.0
    >>> r = flag_report(qartod(ctdkit.make_profile(depth=z, temperature=t)))
    >>> r["n_samples"], r["n_flagged"], r["flags"]["qartod_spike"]
    (30, 1, 1)
    """
    from ctdkit.qc.dataset import flag_name
    from ctdkit.qc.kernels import FLAG_BITS
    from ctdkit.qc.rules import PREPARE_BITS

    shape = ds[variable].shape
    bad = np.zeros(shape, dtype=bool)
    unused = np.zeros(shape, dtype=bool)
    flags: dict[str, int] = {}
    if flag_name(variable) in ds.variables:
        f = np.asarray(ds[flag_name(variable)].values).astype(np.int64)
        bad |= f != 0
        flags.update({r: int(np.count_nonzero(f & b)) for r, b in FLAG_BITS.items()})
    if PREPARE_FLAG in ds.variables:
        f = np.broadcast_to(np.asarray(ds[PREPARE_FLAG].values).astype(np.int64), shape)
        bad |= (f & PREPARE_BAD) != 0
        unused |= (f != 0) & ((f & PREPARE_BAD) == 0)
        flags.update({r: int(np.count_nonzero(f & b)) for r, b in PREPARE_BITS.items()})
    for scheme in FLAG_SCHEMES:
        agg = scheme_flag_name(variable, scheme)
        if agg not in ds.variables:
            continue
        bad |= np.isin(ds[agg].values, (_rules.SUSPECT, _rules.FAIL))
        prefix = f"{variable}_{scheme}_"
        for name in ds.data_vars:
            name = str(name)
            if name.startswith(prefix) and name != agg:
                vals = ds[name].values
                flags[f"{scheme}_{name[len(prefix) :]}"] = int(
                    np.isin(vals, (_rules.SUSPECT, _rules.FAIL)).sum()
                )
    unused &= ~bad
    return {
        "n_samples": int(bad.size),
        "n_flagged": int(bad.sum()),
        "n_unused": int(unused.sum()),
        "n_used": int((~bad & ~unused).sum()),
        "flags": flags,
    }
