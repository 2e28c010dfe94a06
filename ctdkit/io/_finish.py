"""Turn parsed columns into a ctdkit raw cast (one code path for every loader)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from ctdkit.io._common import PathLike
from ctdkit.profile import add_history, make_profile, validate_profile
from ctdkit.variables import SAMPLE_DIM

__all__ = ["finish_cast", "DEPTH_QC_ATTRS"]

#: Attributes of the ``depth_qc`` flag variable (Argo flag scale).
DEPTH_QC_ATTRS = {
    "long_name": "Depth quality flag",
    "flag_values": np.array([1, 9], dtype=np.int8),
    "flag_meanings": "good missing_value",
    "comment": "9: depth is NaN (e.g. glider on deck); the sample is kept but is not valid",
}


def finish_cast(
    core: Mapping[str, np.ndarray],
    *,
    extra: Mapping[str, np.ndarray] | None = None,
    var_attrs: Mapping[str, Mapping[str, Any]] | None = None,
    time: np.ndarray | None = None,
    latitude: float | None = None,
    longitude: float | None = None,
    start_time: Any = None,
    instrument: str | None = None,
    source_file: PathLike | None = None,
    attrs: Mapping[str, Any] | None = None,
    history: Sequence[str] = (),
) -> xr.Dataset:
    """Build the cast with :func:`ctdkit.make_profile`, add attributes, history and checks.

    Samples with finite temperature but NaN depth (on deck, before a fix) are
    kept; they get ``depth_qc = 9``, which :func:`ctdkit.validate_profile` honours.
    """
    extra = dict(extra or {})
    ds = make_profile(
        **{k: v for k, v in core.items()},
        time=time,
        latitude=latitude,
        longitude=longitude,
        start_time=start_time,
        instrument=instrument,
        source_file=str(source_file) if source_file is not None else None,
        extra=extra,
        attrs={k: v for k, v in (attrs or {}).items() if v is not None},
        validate=False,
    )
    variables = ds.variables  # Variables, not ds[name]: a DataArray per name is O(n_vars)
    for name, a in (var_attrs or {}).items():
        if name in variables:
            variables[name].attrs = {**variables[name].attrs, **a}
    depth = ds["depth"].values
    missing = ~np.isfinite(depth)
    if missing.any():
        qc = np.where(missing, 9, 1).astype(np.int8)
        ds["depth_qc"] = ((SAMPLE_DIM,), qc, dict(DEPTH_QC_ATTRS))
        history = [*history, f"{int(missing.sum())} samples without depth kept, depth_qc = 9"]
    if history:
        ds = add_history(ds, *history)
    return validate_profile(ds)
