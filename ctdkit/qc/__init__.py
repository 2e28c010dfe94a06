"""Quality control: flags, never deletions.

:mod:`ctdkit.qc.kernels` holds the numpy kernels (``*_array``, vertical axis
last); :mod:`ctdkit.qc.dataset` the xarray layer that stores their bitmask in a
``qc_flag`` variable.  Both are re-exported here.
"""

from ctdkit.qc.argo import ARGO_TESTS, argo_qc
from ctdkit.qc.chain import CHAIN_TESTS, chain_qc, is_chain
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
from ctdkit.qc.prepare import (
    PREPARE_BITS,
    PREPARE_FLAG,
    is_raw_cast,
    prepare,
    prepare_summary,
)
from ctdkit.qc.qartod import INSTRUMENT_LIMITS, QARTOD_TESTS, flag_report, qartod

__all__ = [
    "ARGO_TESTS",
    "CHAIN_TESTS",
    "INSTRUMENT_LIMITS",
    "PREPARE_BITS",
    "PREPARE_FLAG",
    "QARTOD_TESTS",
    "argo_qc",
    "chain_qc",
    "flag_report",
    "is_chain",
    "is_raw_cast",
    "prepare",
    "prepare_summary",
    "qartod",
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
