"""Vertical temperature gradients ``G = −dT/dz``.

:mod:`ctdkit.gradient.kernels` holds the numpy kernels (first difference,
moving average, fixed-spacing bins); :mod:`ctdkit.gradient.dataset` the xarray
layer (:func:`vertical_gradient`).  Both are re-exported here.
"""

from ctdkit.gradient.dataset import (
    GRADIENT_METHODS,
    LEVEL_DIM,
    gradient_to_dataset,
    vertical_gradient,
)
from ctdkit.gradient.kernels import (
    GradientResult,
    bin_gradient,
    first_difference,
    moving_average_gradient,
)

__all__ = [
    "GRADIENT_METHODS",
    "LEVEL_DIM",
    "GradientResult",
    "bin_gradient",
    "first_difference",
    "gradient_to_dataset",
    "moving_average_gradient",
    "vertical_gradient",
]
