"""``ctdkit reproduce``: regenerate the thesis's figures and tables (:mod:`ctdkit.thesis`)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ctdkit.cli._common import COUNT, SEED, add_common, add_overwrite, check_out, emit_json


def register(sub: Any) -> None:
    """Add the ``reproduce`` subcommand."""
    from ctdkit.thesis import CHAPTERS

    p = sub.add_parser(
        "reproduce",
        help="regenerate the thesis's figures and tables (PNG, results.json, REPORT.md)",
        description="Regenerate every figure and table of the thesis that ctdkit can reproduce "
        "(fig. 4.4–4.8, table 5.1 and fig. 5.3–5.8, fig. 6.3–6.31 and table 6.2, chapter 7) "
        "from the built-in profiles and, with --data, recorded casts (the thesis's MARES casts "
        "are not available). Writes fig_<chapter>_<n>_<name>.png, results.json (ours beside "
        "the thesis's published values) and REPORT.md into --out.",
    )
    p.add_argument("--out", default="reproduce", metavar="DIR", help="output folder (reproduce)")
    p.add_argument("--only", choices=CHAPTERS, help="one chapter only")
    p.add_argument(
        "--data", metavar="DIR", help="folder of real casts, e.g. ../shared/data (optional)"
    )
    p.add_argument("--seed", type=SEED, default=0, metavar="S", help="random seed (0)")
    p.add_argument(
        "--realisations",
        type=COUNT,
        default=100,
        metavar="N",
        help="noisy realisations of the chapter-5 studies (100, as the thesis)",
    )
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit reproduce``."""
    from ctdkit.thesis import reproduce

    if args.realisations < 1:
        raise ValueError(f"--realisations must be >= 1; found {args.realisations}")
    if Path(args.out).is_dir():  # a folder of an earlier run: its results are not replaced
        check_out(args, *(str(Path(args.out) / n) for n in ("results.json", "REPORT.md")))
    result = reproduce(
        args.out,
        only=args.only,
        data=args.data,
        seed=args.seed,
        realisations=args.realisations,
        overwrite=args.overwrite,
    )
    if args.json:
        emit_json(result.to_dict())
        return 0
    from ctdkit.thesis import verdict_counts

    counts = ", ".join(f"{n} {k}" for k, n in verdict_counts(result).items())
    print(
        f"{len(result.figures)} figures, {sum(len(s.tables) for s in result.steps)} tables; "
        f"thesis entries: {counts}; in {result.seconds:.1f} s"
    )
    for s in result.steps:
        if s.skipped:
            print(f"note: {s.name}: {s.skipped}")
    print(f"wrote {args.out}/results.json, {args.out}/REPORT.md and the PNG figures")
    return 0
