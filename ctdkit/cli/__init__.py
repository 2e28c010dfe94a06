"""The ``ctdkit`` command line (argparse, built on the public API only).

Exit status: 0 on success, 2 on usage errors (argparse), 1 on data errors with
a one-line message on stderr (``--debug`` shows the traceback).  Each
subcommand lives in its own module of this package with ``register(sub)``
adding its parser (with ``set_defaults(func=run)``); :data:`SUBCOMMANDS` lists
them, and only the module of the subcommand that runs is imported.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

# ---------------------------------------------------------------------------------------
# The subcommands, in ``--help`` order: name -> (module, one-line help).  ``ctdkit --help``
# is built from this table alone; a run imports only the module of its subcommand, whose
# ``register(sub)`` adds the full parser (with ``set_defaults(func=run)``).
#
# To add a subcommand: write ``ctdkit/cli/<name>.py`` with ``register(sub)`` and
# ``run(args)``, and add one line here (the help must equal the one ``register`` gives:
# tests/test_cli_core.py checks it).
# ---------------------------------------------------------------------------------------
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "read": (
        "ctdkit.cli.read",
        "summarise a cast file (casts, samples, variables, depth range, metadata)",
    ),
    "convert": (
        "ctdkit.cli.convert",
        "convert a cast file to CF netCDF (lossless round trip with ctdkit.read)",
    ),
    "prepare": (
        "ctdkit.cli.prepare",
        "flag in-air samples, pressure glitches, the surface soak, loops and the up leg "
        "of a raw cast (SBE Loop Edit); write the flagged Dataset",
    ),
    "qc": (
        "ctdkit.cli.qc",
        "flag suspect samples (QARTOD, Argo, chain, thesis rule, Wild Edit, median/MAD) "
        "and count flags per reason",
    ),
    "gradient": (
        "ctdkit.cli.gradient",
        "vertical temperature gradient -dT/dz (first difference, moving average or bins)",
    ),
    "fit": (
        "ctdkit.cli.fit",
        "fit a thermocline model (six-parameter, three-parameter, three-layer, tanh, "
        "logistic) to each cast",
    ),
    "derive": (
        "ctdkit.cli.derive",
        "add TEOS-10 variables (gsw): salinity from conductivity, S_A, Θ, σ0, ρ, N²",
    ),
    "lake": (
        "ctdkit.cli.lake",
        "lake descriptors per profile (rLakeAnalyzer parity): thermocline, metalimnion, "
        "Schmidt stability, centre of buoyancy",
    ),
    "spacing": (
        "ctdkit.cli.spacing",
        "sensor count and sensor spacing error study (thesis chapter 5)",
    ),
    "replay": (
        "ctdkit.cli.replay",
        "replay ESC thermocline tracking on a cast or built-in profile",
    ),
    "compare": (
        "ctdkit.cli.compare",
        "run the thermocline trackers side by side on one field (or a suite)",
    ),
    "reproduce": (
        "ctdkit.cli.reproduce",
        "regenerate the thesis's figures and tables (PNG, results.json, REPORT.md)",
    ),
}


class _Version(argparse.Action):
    """``--version``: reads the version only when asked (importlib.metadata costs ~30 ms)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, help="show the version and exit")

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> None:
        import ctdkit

        print(f"ctdkit {ctdkit.__version__}")
        parser.exit()


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The ``ctdkit`` argument parser.

    Parameters
    ----------
    commands : iterable of str, optional
        Subcommands to register in full (their modules are imported); the
        others only get their one-line help.  Default: every subcommand.
    """
    parser = argparse.ArgumentParser(
        prog="ctdkit",
        description="CTD profiles to thermocline knowledge, and ESC replay of thermocline "
        "tracking.",
    )
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    full = set(SUBCOMMANDS if commands is None else commands)
    for name, (module, help_line) in SUBCOMMANDS.items():
        if name in full:
            importlib.import_module(module).register(sub)
        else:
            sub.add_parser(name, help=help_line, add_help=False)
    return parser


def _command(argv: Sequence[str]) -> str | None:
    """The subcommand named in ``argv`` (its first non-option word), if any."""
    return next((a for a in argv if not a.startswith("-")), None)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with arguments ``argv``; return the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command(argv)
    parser = build_parser([command] if command in SUBCOMMANDS else [])
    args = parser.parse_args(argv)
    debug = getattr(args, "debug", False)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = _OneLineWarnings()
            status = args.func(args)
    except KeyboardInterrupt:
        print("ctdkit: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout has gone (``ctdkit ... | head``): stop quietly, as Unix
        # tools do, and point stdout at /dev/null so the final flush cannot fail again
        _silence_stdout()
        return 141
    except MemoryError:
        if debug:
            raise
        print(
            f"ctdkit {args.command}: error: out of memory: the input or the options ask for more "
            "than this machine has (see the caps of ctdkit.limits)",
            file=sys.stderr,
        )
        return 1
    except (ValueError, TypeError, OSError, KeyError, LookupError) as exc:
        if debug:
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"ctdkit {args.command}: error: {msg}", file=sys.stderr)
        return 1
    return int(status or 0)


def _silence_stdout() -> None:
    """Point the file descriptor of ``sys.stdout`` at /dev/null (after a broken pipe)."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a real file (a test's capture)
        pass


class _OneLineWarnings:
    """``warnings.showwarning``: each warning once, on one line (later steps repeat some)."""

    def __init__(self) -> None:
        self.seen: set[str] = set()

    def __call__(self, message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
        text = f"ctdkit: warning: {category.__name__}: {' '.join(str(message).split())}"
        if text not in self.seen:
            self.seen.add(text)
            print(text, file=sys.stderr)


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
