"""Exceptions and warnings raised by ctdkit.

Every error raised for bad *input* is a subclass of :class:`CtdkitError`, which is
itself a :class:`ValueError`, so ``except ValueError`` keeps working for callers
who do not care about the details.
"""

from __future__ import annotations

__all__ = [
    "CtdkitError",
    "CtdkitWarning",
    "FileFormatError",
    "FileHeaderWarning",
    "FitWarning",
    "ImplausibleValueWarning",
    "InsufficientDataWarning",
    "MissingLatitudeWarning",
    "ProfileSchemaError",
    "ThresholdWarning",
]


class CtdkitError(ValueError):
    """Base class of ctdkit's errors about bad input data or arguments."""


class ProfileSchemaError(CtdkitError):
    """A Dataset does not follow the ctdkit profile data model."""


class FileFormatError(CtdkitError):
    """A file cannot be parsed: the message names the file, line or variable."""


class CtdkitWarning(UserWarning):
    """Base class of ctdkit's warnings."""


class ImplausibleValueWarning(CtdkitWarning):
    """Values are outside their physically plausible range (wrong units?)."""


class MissingLatitudeWarning(CtdkitWarning):
    """Latitude unknown: an assumed latitude was used for pressure to depth."""


class InsufficientDataWarning(CtdkitWarning):
    """Too few valid samples for the requested computation."""


class FitWarning(CtdkitWarning):
    """A fit did not converge or is poorly constrained."""


class ThresholdWarning(CtdkitWarning):
    """QC thresholds do not suit the data's sampling (e.g. thesis thresholds on binned casts)."""


class FileHeaderWarning(CtdkitWarning):
    """A file header breaks its format's rules in a way ctdkit can repair (named in the message)."""
