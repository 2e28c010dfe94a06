"""Dataset-level vertical gradients: the xarray layer over :mod:`ctdkit.gradient.kernels`."""

from __future__ import annotations

import warnings
from typing import Any, Literal

import numpy as np
import xarray as xr

from ctdkit._validation import check_choice
from ctdkit.exceptions import InsufficientDataWarning
from ctdkit.gradient import kernels as _gradient
from ctdkit.profile import add_history, profile_arrays, select_leg, split_legs, vertical_dim
from ctdkit.qc.dataset import apply_flags
from ctdkit.qc.prepare import PREPARE_FLAG, is_raw_cast
from ctdkit.qc.prepare import prepare as prepare_cast
from ctdkit.variables import CAST_DIM, SAMPLE_DIM

__all__ = ["GRADIENT_METHODS", "LEVEL_DIM", "gradient_to_dataset", "vertical_gradient"]

GradientMethod = Literal["diff", "moving-average", "bin"]
#: Choices of ``method`` in :func:`vertical_gradient`.
GRADIENT_METHODS = ("diff", "moving-average", "bin")
LegChoice = Literal["auto", "all", "down", "up"]
_LEGS = ("auto", "all", "down", "up")
#: Dimension of the gradient values in :func:`vertical_gradient` output.
LEVEL_DIM = "level"


def _pick_leg(ds: xr.Dataset, leg: LegChoice | int) -> tuple[xr.Dataset, str]:
    if not isinstance(leg, (int, np.integer)) or isinstance(leg, bool):
        check_choice(leg, "leg", _LEGS)
    if leg == "all":
        return ds, "all samples"
    raw_single = vertical_dim(ds) == SAMPLE_DIM and CAST_DIM not in ds["temperature"].dims
    if not raw_single:
        if leg == "auto":
            return ds, "all samples"
        raise ValueError(
            f"leg={leg!r} needs one raw cast (dimension 'sample'); found dims "
            f"{ds['temperature'].dims}: select a cast first or use leg='all'"
        )
    if leg == "auto":
        labelled = split_legs(ds)
        directions = list(labelled["leg_direction"].values)
        if len(directions) < 2:
            return ds, "all samples (one leg)"
        leg = "down" if "down" in directions else 0
        ds = labelled
    picked = select_leg(ds, leg)
    return picked, f"leg {picked.attrs['leg']} ({picked.attrs['leg_direction']})"


def vertical_gradient(
    ds: xr.Dataset,
    method: GradientMethod | Literal["auto"] = "auto",
    *,
    window: int = 10,
    spacing: float = 1.0,
    variable: str = "temperature",
    leg: LegChoice | int = "auto",
    use_flags: bool = True,
    prepare: bool | None = None,
) -> xr.Dataset:
    """Vertical gradient ``G = −dT/dz`` of a cast or of a stack of casts.

    Parameters
    ----------
    ds : xarray.Dataset
        Raw or binned cast(s).
    method : {'auto', 'diff', 'moving-average', 'bin'}, default 'auto'
        First difference (eq. 4.1–4.4), moving average of it over ``window``
        points (eq. 4.5) or fixed-spacing bins of ``spacing`` (fig. 4.7).
        ``'auto'``: bins of ``spacing`` (1 m) on a raw cast
        (:func:`ctdkit.qc.is_raw_cast`) — a first difference between 24 Hz
        samples 4 cm apart is noise — and the first difference otherwise.
    window : int, default 10
        Moving-average window [points] (``'moving-average'`` only).
    spacing : float, default 1.0
        Bin width Δ [m] (``'bin'`` only; the thesis's fig. 4.7 uses 1.6 m).
    variable : str, default 'temperature'
        Temperature variable to differentiate (e.g. ``'temperature_2'``).
    leg : {'auto', 'all', 'down', 'up'} or int, default 'auto'
        Which samples of a raw cast: ``'auto'`` takes the first down-leg when
        the cast has several legs (else all samples); a binned cast or a stack
        always uses all samples.  Mixing legs smears the gradient.
    use_flags : bool, default True
        Leave out samples flagged in the variable's flag variable, if any, and
        samples whose Argo QC flag (``<variable>_qc`` or ``pressure_qc``) is not
        in :data:`ctdkit.io.netcdf.ARGO_GOOD_FLAGS`.
    prepare : bool, optional
        Run :func:`ctdkit.prepare` first (in air, glitches, soak, down leg,
        loops).  Default: on a raw cast not prepared yet.  A prepared cast uses
        the samples of its down profile (``leg='auto'``).

    Returns
    -------
    xarray.Dataset
        ``gradient`` (G) and ``dtdz`` along dim ``level`` with the coordinate
        ``depth`` (position of each value), plus ``max_gradient`` and
        ``z_max_gradient`` per cast; ``attrs`` hold method, window, spacing,
        ``gradient_samples_used`` / ``gradient_samples_total`` (samples left
        after legs and flags), ``gradient_prepared`` and history.

    Raises
    ------
    ValueError
        Unknown ``method`` or ``leg`` (the message lists the choices), or no
        cast with a finite gradient (fewer than two valid samples at different
        depths in every cast).

    Warns
    -----
    InsufficientDataWarning
        Casts of a stack with no finite gradient (named by index; their
        ``max_gradient`` is NaN, the other casts are unaffected).

    Examples
    --------
    >>> import ctdkit
    >>> g = ctdkit.vertical_gradient(ctdkit.datasets.load("thesis-parabola"), "bin")
    >>> round(float(g["max_gradient"]), 3), float(g["z_max_gradient"])
    (0.225, 15.0)
    """
    check_choice(method, "method", ("auto", *GRADIENT_METHODS))
    raw = is_raw_cast(ds) if prepare is None or method == "auto" else None  # (not free)
    if prepare is None:
        prepare = bool(raw) and PREPARE_FLAG not in ds.variables
    if prepare:  # a leg asked for by name: only what is bad in every leg
        chosen = leg == "auto"
        ds = prepare_cast(ds, surface_soak=chosen, down_leg=chosen, loops=chosen)
    if method == "auto":
        method = "bin" if raw else "diff"
    total = int(ds[variable].size) if variable in ds.variables else 0
    if PREPARE_FLAG in ds.variables and leg == "auto" and use_flags:
        leg_note = "prepared down leg"
    else:
        ds, leg_note = _pick_leg(ds, leg)
    before = int(np.isfinite(ds[variable].values).sum()) if variable in ds.variables else 0
    if use_flags:
        ds = apply_flags(ds, variable)
    values, depth, dims = profile_arrays(ds, variable)
    used = int((np.isfinite(values) & np.isfinite(depth)).sum())
    if used == 0 and before:  # (all-NaN data get the kernel's own message below)
        raise ValueError(
            f"{ds.attrs.get('source_file', 'profile')}: no finite gradient of {variable}: every "
            f"sample is flagged ({before} of {total} samples have a value, {leg_note})"
        )
    if method == "diff":
        res = _gradient.first_difference(depth, values)
        call = "first difference"
    elif method == "moving-average":
        res = _gradient.moving_average_gradient(depth, values, window)
        call = f"moving average over {window} points"
    else:
        res = _gradient.bin_gradient(depth, values, spacing)
        call = f"bins of {spacing} m"
    _check_some_gradient(res, values, depth, ds, variable)
    out = gradient_to_dataset(
        res, ds, dims[:-1], f"vertical_gradient: {call}, {leg_note}, {used} of {total} samples"
    )
    out.attrs.update(
        gradient_samples_used=used,
        gradient_samples_total=total,
        gradient_samples=leg_note,
        gradient_prepared=int(PREPARE_FLAG in ds.variables),
    )
    return out


def _check_some_gradient(
    res: _gradient.GradientResult, values: np.ndarray, depth: np.ndarray, ds: xr.Dataset, name: str
) -> None:
    """Raise (one cast) or warn (casts of a stack) where no gradient value is finite."""
    empty = ~np.isfinite(np.asarray(res.max_gradient))
    if not empty.any():
        return
    valid = (np.isfinite(values) & np.isfinite(depth)).sum(axis=-1)
    where = ds.attrs.get("source_file", "profile")
    if empty.all():
        raise ValueError(
            f"{where}: no finite gradient of {name}: at most {int(valid.max())} samples with "
            f"finite {name} and depth (after flags) per cast; expected at least 2 at "
            "different depths"
        )
    bad = np.flatnonzero(empty.ravel())
    detail = ", ".join(f"cast {i} ({int(valid.ravel()[i])} valid samples)" for i in bad[:10])
    warnings.warn(
        f"{where}: no finite gradient of {name} in {bad.size} of {empty.size} casts: {detail}"
        f"{' …' if bad.size > 10 else ''}; their max_gradient is NaN, the others are unaffected",
        InsufficientDataWarning,
        stacklevel=3,
    )


def gradient_to_dataset(
    res: _gradient.GradientResult, ds: xr.Dataset, lead: tuple, history: str
) -> xr.Dataset:
    """Wrap a :class:`~ctdkit.gradient.GradientResult` as a Dataset (dims ``lead + ('level',)``)."""
    dims = (*lead, LEVEL_DIM)
    units = "degree_Celsius m-1"
    coords: dict[str, Any] = {
        "depth": (
            dims,
            res.depth,
            {"long_name": "Depth of the gradient value", "units": "m", "positive": "down"},
        ),
    }
    for name, c in ds.coords.items():
        if c.dims and all(d in lead for d in c.dims):
            coords[str(name)] = c
    out = xr.Dataset(
        {
            "gradient": (
                dims,
                res.gradient,
                {
                    "long_name": "Vertical temperature gradient -dT/dz "
                    "(positive where T falls with depth)",
                    "units": units,
                },
            ),
            "dtdz": (dims, res.dtdz, {"long_name": "dT/dz", "units": units}),
            "max_gradient": (
                lead,
                np.asarray(res.max_gradient),
                {"long_name": "Largest -dT/dz", "units": units},
            ),
            "z_max_gradient": (
                lead,
                np.asarray(res.z_max_gradient),
                {"long_name": "Depth of the largest -dT/dz", "units": "m"},
            ),
        },
        coords=coords,
        attrs={**ds.attrs, "gradient_method": res.method},
    )
    if res.window is not None:
        out.attrs["gradient_window"] = res.window
    if res.spacing is not None:
        out.attrs["gradient_spacing_m"] = res.spacing
    return add_history(out, history)
