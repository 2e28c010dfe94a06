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
    "LimitExceededError",
    "MissingLatitudeWarning",
    "OutputExistsError",
    "ProfileSchemaError",
    "ThresholdWarning",
    "UnsafeFileError",
    "WriteError",
]


class CtdkitError(ValueError):
    """Base class of ctdkit's errors about bad input data or arguments."""


class ProfileSchemaError(CtdkitError):
    """A Dataset does not follow the ctdkit profile data model."""


class FileFormatError(CtdkitError):
    """A file cannot be parsed: the message names the file, line or variable."""


class LimitExceededError(CtdkitError):
    """An input or option asks for more work than a cap of :mod:`ctdkit.limits` allows."""


class UnsafeFileError(FileFormatError):
    """A file would make ctdkit read outside it (HDF5 external storage or links, plugins)."""


class OutputExistsError(CtdkitError):
    """An output file exists (pass ``overwrite=True``/``--overwrite``) or is one of the inputs."""


class WriteError(OSError):
    """Writing an output failed (disk full, folder missing, no permission); nothing was left.

    ``str()`` is the one-line message; ``errno`` and ``filename`` are set as for ``OSError``.
    """

    def __str__(self) -> str:
        return str(self.strerror)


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
