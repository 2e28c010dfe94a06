"""The ``ctdkit`` command line (argparse, built on the public API only).

Exit status: 0 on success, 2 on usage errors (argparse), 1 on data errors with
a one-line message on stderr (``--debug`` shows the traceback).  Each
subcommand lives in its own module of this package with ``register(sub)``
adding its parser (with ``set_defaults(func=run)``).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

from ctdkit import __version__

__all__ = ["main", "build_parser"]

#: Subcommand modules, in ``--help`` order.
SUBCOMMANDS = (
    "read",
    "convert",
    "qc",
    "gradient",
    "fit",
    "spacing",
    "replay",
    "compare",
    "reproduce",
    "prepare",
)


def build_parser() -> argparse.ArgumentParser:
    """The ``ctdkit`` argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="ctdkit",
        description="CTD profiles to thermocline knowledge, and ESC replay of thermocline "
        "tracking.",
    )
    parser.add_argument("--version", action="version", version=f"ctdkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"ctdkit.cli.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with arguments ``argv``; return the exit status."""
    parser = build_parser()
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
    except (ValueError, TypeError, OSError, KeyError, LookupError) as exc:
        if debug:
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"ctdkit {args.command}: error: {msg}", file=sys.stderr)
        return 1
    return int(status or 0)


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
