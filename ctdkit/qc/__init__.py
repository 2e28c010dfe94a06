"""Quality control: flags, never deletions.

:mod:`ctdkit.qc.kernels` holds the numpy kernels (``*_array``, vertical axis
last); :mod:`ctdkit.qc.dataset` the xarray layer that stores their bitmask in a
``qc_flag`` variable.  Both are re-exported here.
"""

from ctdkit.qc.dataset import (
    apply_flags,
    clean,
    despike,
    flag_name,
    median_mad,
    qc_summary,
    stuck_value,
    wild_edit,
)
from ctdkit.qc.kernels import (
    FLAG_BITS,
    Engine,
    QCResult,
    decode_flags,
    despike_array,
    flag_attrs,
    median_mad_array,
    numba_available,
    stuck_value_array,
    wild_edit_array,
)

__all__ = [
    "FLAG_BITS",
    "Engine",
    "QCResult",
    "apply_flags",
    "clean",
    "decode_flags",
    "despike",
    "despike_array",
    "flag_attrs",
    "flag_name",
    "median_mad",
    "median_mad_array",
    "numba_available",
    "qc_summary",
    "stuck_value",
    "stuck_value_array",
    "wild_edit",
    "wild_edit_array",
]
