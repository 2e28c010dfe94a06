"""Preparation of a raw cast for analysis: flag what is not the water column going down.

:func:`prepare` is the one step a raw cast (samples in time order, dimension
``sample``) needs before a gradient or a fit means anything.  It adds a
``prepare_flag`` bitmask (one per sample, for every variable) and never
deletes a sample:

=====  ==================  ==========================================================
bit    reason              rule (source)
=====  ==================  ==========================================================
1      ``in_air``          depth < 0 or pressure < ``min_pressure`` (Sea-Bird Loop Edit,
                           deck pressure; Argo QC manual test 6, pressure ≥ −5 dbar)
2      ``pressure_glitch`` an isolated depth no vehicle can reach, > 1 m + 5 m/s × 2 dt
                           from the 5-scan running median (Sea-Bird Wild Edit, on pressure)
4      ``surface_soak``    samples before the down leg starts: deck, soak, the rise after
                           the soak (Sea-Bird Loop Edit, "remove surface soak")
8      ``loop``            down-leg samples slower than the minimum velocity or shallower
                           than the deepest sample so far (Sea-Bird Loop Edit)
16     ``not_down_leg``    samples after the bottom of the cast (the up leg)
=====  ==================  ==========================================================

Bits 1–2 mark bad samples, bits 4–16 samples that are good water but not the
down profile.  :func:`ctdkit.apply_flags` leaves out every sample with a bit
set (and masks its depth, so a −26 730 dbar glitch cannot stretch a bin grid).
Stuck sensors are flagged in the variable's own ``qc_flag`` by
:func:`ctdkit.stuck_value`.  A binned cast, a stack of casts, a thermistor
chain or a moored record (less than ``min_span`` of vertical range) is returned
unchanged (with a ``history`` line saying so).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from ctdkit.exceptions import ProfileSchemaError
from ctdkit.profile import add_history, vertical_dim
from ctdkit.qc import rules as _rules
from ctdkit.qc.dataset import flag_name, stuck_value
from ctdkit.qc.kernels import FLAG_BITS
from ctdkit.qc.rules import PREPARE_BAD, PREPARE_BITS, PREPARE_FLAG
from ctdkit.variables import CAST_DIM, SAMPLE_DIM

__all__ = [
    "PREPARE_BAD",
    "PREPARE_BITS",
    "PREPARE_FLAG",
    "is_raw_cast",
    "prepare",
    "prepare_summary",
    "sample_seconds",
]

_BINNED_UNITS = ("decibars", "meters", "metres", "dbar", "m")


def sample_seconds(ds: xr.Dataset) -> np.ndarray | None:
    """Time of each sample of a raw cast [s from the first], from ``time`` or ``attrs['interval']``.

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 1.0, 2.0], temperature=[3.0, 2.0, 1.0])
    >>> ds.attrs["interval"], ds.attrs["interval_unit"] = 0.25, "seconds"
    >>> sample_seconds(ds).tolist()
    [0.0, 0.25, 0.5]
    """
    if "time" in ds.variables and ds["time"].dims == (SAMPLE_DIM,):
        t = ds["time"].values
        if np.issubdtype(t.dtype, np.datetime64):
            s = (t - t[0]) / np.timedelta64(1, "s")
            s = np.asarray(s, dtype=np.float64)
            if np.isfinite(s).sum() >= 2 and np.nanmax(s) > 0:
                return s
    if str(ds.attrs.get("interval_unit", "")).lower() == "seconds":
        try:
            step = float(ds.attrs["interval"])
        except (KeyError, TypeError, ValueError):
            return None
        if step > 0:
            return np.arange(ds.sizes[SAMPLE_DIM], dtype=np.float64) * step
    return None


def is_raw_cast(ds: xr.Dataset, *, min_span: float = 2.0) -> bool:
    """True for one raw cast: samples in time order that travel at least ``min_span`` vertically.

    False for a binned cast (dimension ``depth``, or a Sea-Bird file binned in
    decibars/metres, or levels at least 0.5 m apart going down), a stack of
    casts, a thermistor chain and a moored record.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.r_[np.linspace(0, 20, 400), np.linspace(20, 0, 400)]
    >>> is_raw_cast(ctdkit.make_profile(depth=z, temperature=20 - 0.1 * z))
    True
    >>> is_raw_cast(ctdkit.make_profile(depth=np.arange(20.0), temperature=np.arange(20.0)))
    False
    """
    if vertical_dim(ds) != SAMPLE_DIM or CAST_DIM in ds["temperature"].dims:
        return False
    if ds["depth"].ndim != 1 or str(ds.attrs.get("interval_unit", "")).lower() in _BINNED_UNITS:
        return False
    z = np.asarray(ds["depth"].values, dtype=np.float64)
    z = z[np.isfinite(z)]
    if z.size < 3 or z.max() - z.min() < min_span:
        return False
    step = np.diff(z)
    return not bool((step >= 0.5).all())  # levels at least 0.5 m apart, going down: binned


def _where(ds: xr.Dataset) -> str:
    return str(ds.attrs.get("source_file", "cast"))


def prepare(
    ds: xr.Dataset,
    *,
    in_air: bool = True,
    glitches: bool = True,
    surface_soak: bool = True,
    down_leg: bool = True,
    loops: bool = True,
    stuck: bool = True,
    min_pressure: float = 0.0,
    max_speed: float = 5.0,
    min_velocity: float | None = None,
    max_soak_depth: float = 20.0,
    min_span: float = 2.0,
    variables: tuple[str, ...] | None = None,
) -> xr.Dataset:
    """Flag the samples of a raw cast that are not the down profile in water; delete nothing.

    Parameters
    ----------
    ds : xarray.Dataset
        One raw cast (dimension ``sample``, time order).  Anything else is
        returned unchanged (see :func:`is_raw_cast`).
    in_air, glitches, surface_soak, down_leg, loops, stuck : bool, default True
        Switch each step off with False.  ``surface_soak`` flags what comes
        before the down leg, ``down_leg`` what comes after its bottom,
        ``loops`` the slow and reversing samples within it (Loop Edit),
        ``stuck`` runs a trailing :func:`ctdkit.stuck_value` on ``variables``.
    min_pressure : float, default 0.0
        Pressure below which a sample is in air [dbar] (when ``pressure`` exists).
    max_speed : float, default 5.0
        Fastest plausible vertical speed [m/s] (pressure-glitch rule).
    min_velocity : float, optional
        Fixed minimum descent rate [m/s]; default 20 % of the median descent
        rate (see :func:`ctdkit.qc.rules.loop_edit_array`).
    max_soak_depth : float, default 20.0
        Deepest surface soak [m].
    min_span : float, default 2.0
        Smallest leg [m]; a record with less vertical range is not a cast.
    variables : tuple of str, optional
        Variables for the stuck-value test (default: ``temperature`` and
        ``temperature_2`` when present).

    Returns
    -------
    xarray.Dataset
        A copy with ``prepare_flag`` (bits :data:`PREPARE_BITS`, CF
        ``flag_masks``/``flag_meanings``), the ``qc_flag`` of the stuck-value
        test, and one ``history`` line per step with its counts.

    Raises
    ------
    ValueError
        The cast has no sample in water, or every sample is flagged (the
        message names the file and the counts).

    Notes
    -----
    The rules follow the Sea-Bird SBE Data Processing manual (modules *Loop
    Edit* and *Wild Edit*), the Argo QC manual (test 6, test 8) and the IOOS
    QARTOD T/S manual (tests 4 flat line, 6 spike); see the table in
    :mod:`ctdkit.qc.prepare`.  Use it as ``ctdkit.apply_flags(prepare(ds))``,
    or let :func:`ctdkit.vertical_gradient` call it on a raw cast.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.r_[-0.5, -0.4, np.linspace(0.2, 30, 300), np.linspace(30, 0, 300)]
    >>> z[100] = -26730.0
    >>> ds = ctdkit.make_profile(depth=z, temperature=np.clip(20 - 0.3 * z, 0, 30), validate=False)
    >>> ds.attrs["interval"], ds.attrs["interval_unit"] = 0.25, "seconds"
    >>> s = prepare_summary(prepare(ds))
    >>> s["flags"]["in_air"], s["flags"]["pressure_glitch"], s["n_used"]
    (2, 1, 298)
    """
    if not is_raw_cast(ds, min_span=min_span):
        return add_history(ds, "prepare: not one raw cast (binned, a stack or a chain): unchanged")
    if "depth" not in ds.variables:
        raise ProfileSchemaError(f"{_where(ds)}: no depth variable to prepare the cast")
    z = np.asarray(ds["depth"].values, dtype=np.float64)
    n = z.size
    flags = np.zeros(n, dtype=np.uint8)
    if PREPARE_FLAG in ds.variables:  # re-preparing: start again
        ds = ds.drop_vars(PREPARE_FLAG)
    seconds = sample_seconds(ds)
    lines: list[str] = []
    if glitches:
        glitch = _rules.pressure_glitch_array(z, seconds, max_speed=max_speed)
        flags[glitch] |= PREPARE_BITS["pressure_glitch"]
        lines.append(f"pressure glitches (> {max_speed} m/s from the median): {int(glitch.sum())}")
    if in_air:
        p = ds["pressure"].values if "pressure" in ds.variables else None
        air = _rules.in_air_array(z, p, min_pressure=min_pressure)
        air &= flags == 0  # an isolated glitch is not a stay in air
        flags[air] |= PREPARE_BITS["in_air"]
        lines.append(f"in air (depth < 0 or pressure < {min_pressure} dbar): {int(air.sum())}")
    water = (flags == 0) & np.isfinite(z)
    if not water.any():
        raise ValueError(
            f"{_where(ds)}: no sample in water: {int((flags & 1 != 0).sum())} of {n} samples "
            f"in air (depth < 0 or pressure < {min_pressure} dbar), "
            f"{int((flags & 2 != 0).sum())} pressure glitches, {int((~np.isfinite(z)).sum())} "
            "without depth"
        )
    if surface_soak or down_leg or loops:
        le = _rules.loop_edit_array(
            z,
            seconds,
            valid=water,
            min_velocity=min_velocity,
            max_soak_depth=max_soak_depth,
            min_span=min_span,
        )
        if le.start < 0:
            lines.append("no down leg found: legs left as they are")
        else:
            for on, name, mask in (
                (surface_soak, "surface_soak", le.surface_soak),
                (loops, "loop", le.loop),
                (down_leg, "not_down_leg", le.not_down_leg),
            ):
                if on:
                    flags[mask] |= PREPARE_BITS[name]
            soak = f", soak at {le.soak_depth:.1f} m" if np.isfinite(le.soak_depth) else ""
            vel = (
                f", min velocity {le.min_velocity:.3g} m/s"
                if np.isfinite(le.min_velocity)
                else ", no time: velocity rule off"
            )
            lines.append(
                f"down leg samples {le.start}…{le.bottom} (to {z[le.bottom]:.1f} m){soak}{vel}; "
                f"surface soak {int(le.surface_soak.sum()) if surface_soak else 'off'}, "
                f"loops {int(le.loop.sum()) if loops else 'off'}, "
                f"after the bottom {int(le.not_down_leg.sum()) if down_leg else 'off'}"
            )
    out = ds.copy()
    out[PREPARE_FLAG] = (
        (SAMPLE_DIM,),
        flags,
        {
            "long_name": "ctdkit raw-cast preparation flags (bitmask)",
            "flag_masks": np.array(list(PREPARE_BITS.values()), dtype=np.uint8),
            "flag_meanings": " ".join(PREPARE_BITS),
            "comment": "0 = a sample of the down profile in water. in_air and pressure_glitch "
            "mark bad samples; surface_soak, loop and not_down_leg good water that is not "
            "the down profile (SBE Data Processing Loop Edit). Nothing is removed.",
        },
    )
    out = add_history(out, "prepare: " + "; ".join(lines))
    if stuck:
        names = variables or tuple(v for v in ("temperature", "temperature_2") if v in ds)
        # on the depths of the good samples: a glitch must not count as metres travelled
        good = xr.DataArray((flags & PREPARE_BAD) == 0, dims=(SAMPLE_DIM,))
        for name in names:
            hide = {v: out[v].where(good) for v in ("depth", "temperature", name)}
            done = stuck_value(out.assign(hide), name)
            qc = done[flag_name(name)].copy()
            hidden = ~good.values & np.isfinite(out[name].values)  # not missing: in air
            qc.values[hidden] &= np.uint8(~FLAG_BITS["missing"] & 0xFF)
            out[flag_name(name)] = qc
            out[name].attrs = done[name].attrs
            n_stuck = int(np.count_nonzero(qc.values & FLAG_BITS["stuck_value"]))
            out = add_history(
                out, f"prepare: stuck_value on {name} (samples not in air): {n_stuck} flagged"
            )
    if not (flags == 0).any():
        raise ValueError(f"{_where(ds)}: every sample is flagged by prepare: {lines}")
    return out


def prepare_summary(ds: xr.Dataset) -> dict[str, Any]:
    """Counts of :func:`prepare`: ``n_samples``, ``n_bad``, ``n_unused``, ``n_used`` and ``flags``.

    Examples
    --------
    >>> import ctdkit
    >>> prepare_summary(ctdkit.make_profile(depth=[0.0, 1.0], temperature=[2.0, 1.0]))["prepared"]
    False
    """
    if PREPARE_FLAG not in ds.variables:
        n = int(ds["depth"].size)
        return {"prepared": False, "n_samples": n, "n_used": n, "n_bad": 0, "n_unused": 0}
    f = np.asarray(ds[PREPARE_FLAG].values).astype(np.int64)
    bad = (f & PREPARE_BAD) != 0
    return {
        "prepared": True,
        "n_samples": int(f.size),
        "n_used": int((f == 0).sum()),
        "n_bad": int(bad.sum()),
        "n_unused": int(((f != 0) & ~bad).sum()),
        "flags": {r: int(np.count_nonzero(f & b)) for r, b in PREPARE_BITS.items()},
    }
