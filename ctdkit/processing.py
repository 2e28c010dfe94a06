"""Former home of the Dataset-level QC and gradients (kept so user scripts keep working).

QC now lives in :mod:`ctdkit.qc` (:mod:`ctdkit.qc.dataset`) and gradients in
:mod:`ctdkit.gradient` (:mod:`ctdkit.gradient.dataset`); this module re-exports
their public names.
"""

from ctdkit.gradient.dataset import (
    GRADIENT_METHODS,
    LEVEL_DIM,
    GradientMethod,
    LegChoice,
    gradient_to_dataset,
    vertical_gradient,
)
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

__all__ = [
    "GRADIENT_METHODS",
    "LEVEL_DIM",
    "GradientMethod",
    "LegChoice",
    "apply_flags",
    "clean",
    "despike",
    "flag_name",
    "gradient_to_dataset",
    "median_mad",
    "qc_summary",
    "stuck_value",
    "vertical_gradient",
    "wild_edit",
]
