"""Safe file access: read regular files only, write outputs atomically without clobbering.

Every writer of ctdkit (:func:`ctdkit.write_netcdf`, the ``--out`` of the
command line) goes through :func:`write_atomic`:

* an existing output is refused unless ``overwrite=True`` (``--overwrite``), and
  an output that *is* one of the inputs (same inode, whatever the path) is
  always refused;
* the data go to a temporary file in the target folder, which is flushed to
  disk and renamed into place (atomic on POSIX), so a failure half-way leaves
  the old file, or nothing, and two processes writing one path leave one
  complete file;
* a failure is one :class:`~ctdkit.exceptions.WriteError` line saying what
  happened: disk full, folder missing, no permission, read-only file system.

Readers open only regular files (:func:`check_input_file`): a FIFO would block
for ever, ``/dev/zero`` never ends, a folder is not a cast.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

from ctdkit.exceptions import FileFormatError, OutputExistsError, WriteError

__all__ = [
    "check_input_file",
    "check_output",
    "check_output_folder",
    "make_output_folder",
    "names_source",
    "naming_source",
    "write_atomic",
    "write_text_atomic",
]

PathLike = str | os.PathLike

_KINDS = (
    (stat.S_ISFIFO, "named pipe (FIFO)"),
    (stat.S_ISCHR, "character device"),
    (stat.S_ISBLK, "block device"),
    (stat.S_ISSOCK, "socket"),
)


@contextlib.contextmanager
def naming_source(ds: Any) -> Iterator[None]:
    """Prefix a ``ValueError`` raised inside with the file ``ds`` was read from.

    A Dataset of :func:`ctdkit.read` carries its ``source_file`` attribute; an
    error about its content ("no variable 'nosuch'") then says which file.  The
    error keeps its type; one that names the file already is left as it is.

    Examples
    --------
    >>> import xarray as xr
    >>> ds = xr.Dataset(attrs={"source_file": "cast.cnv"})
    >>> with naming_source(ds):
    ...     raise ValueError("profile has no variable 'nosuch'")
    Traceback (most recent call last):
    ...
    ValueError: cast.cnv: profile has no variable 'nosuch'
    """
    try:
        yield
    except ValueError as exc:
        source = getattr(ds, "attrs", {}).get("source_file")
        if not source or str(source) in str(exc):
            raise
        try:
            new = type(exc)(f"{source}: {exc}")
        except Exception:  # pragma: no cover - an exception type with another signature
            raise exc from None
        raise new from None


_P = ParamSpec("_P")
_R = TypeVar("_R")


def names_source(func: Callable[_P, _R]) -> Callable[_P, _R]:
    """Decorator: :func:`naming_source` of the Dataset passed first to ``func``."""
    import functools

    @functools.wraps(func)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        with naming_source(args[0] if args else None):
            return func(*args, **kwargs)

    return wrapper


def check_input_file(path: PathLike, what: str = "a cast file") -> os.stat_result:
    """``os.stat`` of ``path`` if it is a regular file (symlinks followed), else an error.

    ``what`` names the expected file in the messages (``"a bathymetry (.bth) file"``).

    Raises
    ------
    FileNotFoundError
        ``path`` does not exist.
    IsADirectoryError
        ``path`` is a folder.
    PermissionError
        ``path`` cannot be read.
    FileFormatError
        ``path`` is a FIFO, a device or a socket (reading it could block or never end).

    Examples
    --------
    >>> check_input_file("/dev/zero")
    Traceback (most recent call last):
    ...
    ctdkit.exceptions.FileFormatError: /dev/zero: a character device, not a regular file; ...
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except PermissionError:
        raise PermissionError(f"{path}: no permission to read it") from None
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot be read ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(f"{path}: is a directory, expected {what}")
    if not stat.S_ISREG(st.st_mode):
        kind = next((k for test, k in _KINDS if test(st.st_mode)), "special file")
        raise FileFormatError(f"{path}: a {kind}, not a regular file; expected {what}")
    if not os.access(path, os.R_OK):
        raise PermissionError(f"{path}: no permission to read it")
    return st


def _same_file(a: PathLike, b: PathLike) -> bool:
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def _folder(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def check_output(
    path: PathLike, *, inputs: Iterable[PathLike | None] = (), overwrite: bool = False
) -> Path:
    """Check that ``path`` may be written; return it as a :class:`~pathlib.Path`.

    Parameters
    ----------
    path : str or path-like
        The output file.
    inputs : iterable of path-like
        The files the output is computed from (``None`` and ``'-'`` are skipped).
    overwrite : bool, default False
        Allow replacing an existing ``path``.

    Raises
    ------
    OutputExistsError
        ``path`` is one of ``inputs`` (same inode: also through a link or
        another spelling), or exists and ``overwrite`` is false, or is a folder.
    WriteError
        The folder of ``path`` does not exist, is not a folder or is not writable.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.nc"
    >>> _ = p.write_bytes(b"x")
    >>> check_output(p, inputs=[p])
    Traceback (most recent call last):
    ...
    ctdkit.exceptions.OutputExistsError: output ... is the input ... (the same file): ...
    """
    out = Path(path)
    for inp in inputs:
        if inp is not None and str(inp) != "-" and _same_file(out, inp):
            raise OutputExistsError(
                f"output {out} is the input {inp} (the same file): write to another path"
            )
    if out.is_dir():
        raise OutputExistsError(f"output {out} is a folder; expected a file name")
    if out.exists() and not overwrite:
        raise OutputExistsError(
            f"output {out} exists; pass --overwrite (overwrite=True) to replace it"
        )
    check_output_folder(_folder(out), out)
    return out


def check_output_folder(folder: Path, out: PathLike) -> None:
    """Raise :class:`WriteError` unless ``folder`` (of output ``out``) exists and is writable."""
    if not folder.exists():
        raise WriteError(errno.ENOENT, f"cannot write {out}: folder {folder} does not exist")
    if not folder.is_dir():
        raise WriteError(errno.ENOTDIR, f"cannot write {out}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise WriteError(
            errno.EACCES, f"cannot write {out}: no permission to write in folder {folder}"
        )


def make_output_folder(folder: PathLike) -> Path:
    """Create the output folder ``folder`` (and its parents) if needed; return it.

    Raises
    ------
    OutputExistsError
        ``folder`` exists and is not a folder (a file of that name).
    WriteError
        It cannot be created: one line naming it and why (no permission, a
        parent that is a file, a read-only file system).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> base = pathlib.Path(tempfile.mkdtemp())
    >>> make_output_folder(base / "run" / "one").is_dir()
    True
    >>> _ = (base / "report").write_text("x")
    >>> make_output_folder(base / "report")
    Traceback (most recent call last):
    ...
    ctdkit.exceptions.OutputExistsError: output folder ... is a file; expected a folder ...
    """
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(
            f"output folder {out} is a file; expected a folder (or a new name) to write into"
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parent = next((p for p in out.parents if p.exists()), Path("."))
        if not parent.is_dir():
            reason = f"{parent} is a file, not a folder"
        else:
            reason = _reason(exc, parent)[1]
        raise WriteError(
            exc.errno or errno.EIO, f"cannot create folder {out}: {reason}", str(out)
        ) from None
    return out


_REASONS = {
    errno.ENOSPC: "disk full (no space left on device)",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
    errno.EACCES: "no permission to write in folder {folder}",
    errno.EPERM: "no permission to write in folder {folder}",
    errno.ENOENT: "folder {folder} does not exist",
    errno.ENOTDIR: "{folder} is not a folder",
    errno.EFBIG: "file too large for the file system",
}


def _reason(exc: BaseException, folder: Path) -> tuple[int, str]:
    """(errno, what happened) of a failed write, in words."""
    code = getattr(exc, "errno", None)
    if code == errno.ENOENT and folder.is_dir():  # e.g. /proc: a folder taking no new files
        return code, f"folder {folder} does not take new files ({exc.strerror})"  # type: ignore[attr-defined]
    if isinstance(code, int) and code in _REASONS:
        return code, _REASONS[code].format(folder=folder)
    if not folder.is_dir():
        return errno.ENOENT, _REASONS[errno.ENOENT].format(folder=folder)
    try:
        vfs = os.statvfs(folder)
        if vfs.f_bavail * vfs.f_frsize < 1024**2:  # the netCDF library says only "HDF error"
            return errno.ENOSPC, _REASONS[errno.ENOSPC]
    except OSError:  # pragma: no cover - statvfs of an existing folder
        pass
    text = " ".join(str(getattr(exc, "strerror", None) or exc).split()) or type(exc).__name__
    return (code if isinstance(code, int) else errno.EIO), text


def write_atomic(
    path: PathLike,
    write: Callable[[Path], Any],
    *,
    inputs: Iterable[PathLike | None] = (),
    overwrite: bool = False,
) -> Path:
    """Write ``path`` through ``write(tmp)`` into a temporary file, then rename it into place.

    Parameters
    ----------
    path : str or path-like
        The output file.
    write : callable
        ``write(tmp)`` writes the whole output to the path ``tmp`` (in the
        folder of ``path``, with the same suffix, so writers that choose the
        format from the extension still work).
    inputs, overwrite
        See :func:`check_output`.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputExistsError
        See :func:`check_output`; also when another process created ``path``
        meanwhile (``overwrite=False`` is honoured to the end).
    WriteError
        The write failed: one line naming ``path`` and the reason; the old
        file (if any) is untouched and no temporary file is left.

    Notes
    -----
    The temporary file is flushed with ``fsync`` before the rename, and gets
    the permissions of the file it replaces (else ``0666 & ~umask``).  Without
    ``overwrite`` the final step is a hard link, which fails if ``path``
    appeared in the meantime (a plain rename is used where the file system has
    no hard links).  Errors raised by ``write`` that are not about the file
    system (a ``TypeError`` for an attribute netCDF cannot store …) propagate
    unchanged, after the clean-up.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "notes.txt"
    >>> _ = write_atomic(p, lambda tmp: tmp.write_text("one"))
    >>> _ = write_atomic(p, lambda tmp: tmp.write_text("two"), overwrite=True)
    >>> p.read_text(), sorted(x.name for x in p.parent.iterdir())
    ('two', ['notes.txt'])
    """
    out = check_output(path, inputs=inputs, overwrite=overwrite)
    folder = _folder(out)
    existed = out.exists()
    tmp: Path | None = None
    try:
        fd, name = tempfile.mkstemp(prefix=f".{out.name}.", suffix=f".tmp{out.suffix}", dir=folder)
        os.close(fd)
        tmp = Path(name)
        write(tmp)
        os.chmod(tmp, stat.S_IMODE(os.stat(out).st_mode) if existed else _default_mode())
        _fsync(tmp)
        if overwrite:
            os.replace(tmp, out)
        else:
            _link_no_clobber(tmp, out)
        tmp = None
        _fsync(folder)
    except BaseException as exc:
        if tmp is not None:
            try:
                tmp.unlink()
            except OSError:
                pass
        if isinstance(exc, (OSError, RuntimeError)) and not isinstance(exc, WriteError):
            code, reason = _reason(exc, folder)
            kept = "the old file is kept" if existed else "nothing was written"
            raise WriteError(code, f"cannot write {out}: {reason}; {kept}", str(out)) from None
        raise
    return out


def write_text_atomic(
    path: PathLike,
    text: str,
    *,
    inputs: Iterable[PathLike | None] = (),
    overwrite: bool = False,
) -> Path:
    """:func:`write_atomic` of a UTF-8 text file."""
    return write_atomic(
        path, lambda tmp: tmp.write_text(text, encoding="utf-8"), inputs=inputs, overwrite=overwrite
    )


def _link_no_clobber(tmp: Path, out: Path) -> None:
    try:
        os.link(tmp, out)
    except FileExistsError:
        raise OutputExistsError(
            f"output {out} was created by another process meanwhile; pass --overwrite "
            "(overwrite=True) to replace it"
        ) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
            raise
        os.replace(tmp, out)  # a file system without hard links
        return
    tmp.unlink()


def _default_mode() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _fsync(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - a folder that cannot be opened
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse fsync of a folder
        pass
    finally:
        os.close(fd)
