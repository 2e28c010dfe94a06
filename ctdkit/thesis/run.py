"""The driver of ``ctdkit reproduce``: run the chapter steps, write figures, JSON and report."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Literal

from ctdkit.thesis import chapter4, chapter5, chapter6, chapter7
from ctdkit.thesis.context import Context
from ctdkit.thesis.model import FigureSpec, ReproduceResult, StepResult
from ctdkit.thesis.report import jsonable, report_markdown

__all__ = ["CHAPTERS", "Chapter", "reproduce", "steps"]

Chapter = Literal["chapter4", "chapter5", "chapter6", "chapter7"]
CHAPTERS: tuple[str, ...] = ("chapter4", "chapter5", "chapter6", "chapter7")

#: The steps, in order: (chapter, step name, function).
_STEPS: tuple[tuple[str, str, Callable[[Context], StepResult]], ...] = (
    ("chapter4", "_chapter4", chapter4.gradients),
    ("chapter5", "_chapter5", chapter5.sensors),
    ("chapter6", "_chapter6_vehicle", chapter6.vehicle),
    ("chapter6", "_chapter6_esc", chapter6.esc_blocks),
    ("chapter6", "_chapter6_maf_energy", chapter6.maf_energy),
    ("chapter7", "_chapter7_static", chapter7.static),
    ("chapter7", "_chapter7_time_varying", chapter7.time_varying),
    ("chapter7", "_chapter7_real", chapter7.real_casts),
)


def steps(only: str | None = None) -> list[str]:
    """Names of the steps run for ``only`` (a chapter) or all.

    Examples
    --------
    >>> steps("chapter5")
    ['_chapter5']
    """
    if only is not None and only not in CHAPTERS:
        raise ValueError(f"only must be one of {list(CHAPTERS)}; found {only!r}")
    return [name for ch, name, _ in _STEPS if only is None or ch == only]


def reproduce(
    out: str | Path | None = None,
    *,
    only: Chapter | None = None,
    data: str | Path | None = None,
    seed: int = 0,
    realisations: int = 100,
    progress: bool | None = None,
    overwrite: bool = False,
) -> ReproduceResult:
    """Regenerate the thesis's figures and tables; write them to ``out`` when given.

    Parameters
    ----------
    out : path, optional
        Folder for the PNG figures, ``results.json`` and ``REPORT.md`` (created).
    only : {'chapter4', 'chapter5', 'chapter6', 'chapter7'}, optional
        Run one chapter only.
    data : path, optional
        Folder of real casts (``../shared/data``) for fig. 4.4–4.8 and 7.11–7.12.
    seed : int, default 0
        Seed of the noisy realisations.
    realisations : int, default 100
        Noisy realisations of the chapter-5 studies (thesis: 100).
    progress : bool, optional
        tqdm bar over the steps on stderr; default: only when stderr is a terminal.
    overwrite : bool, default False
        Replace the ``results.json`` and ``REPORT.md`` of an earlier run in ``out``
        (otherwise :class:`~ctdkit.exceptions.OutputExistsError`).

    Returns
    -------
    ReproduceResult

    Raises
    ------
    OutputExistsError
        ``out`` is an existing file, not a folder.
    WriteError
        ``out`` cannot be created (no permission, a parent that is a file).
    """
    import sys

    from tqdm.auto import tqdm

    names = steps(only)
    chosen = [(name, f) for _, name, f in _STEPS if name in names]
    data_path = None if data is None else Path(data)
    if data_path is not None and not data_path.is_dir():
        raise ValueError(f"--data must be a folder of casts; found {str(data)!r}")
    ctx = Context(data_path, seed, realisations)
    show = sys.stderr.isatty() if progress is None else progress
    t0 = time.perf_counter()
    results: list[StepResult] = []
    files: list[str] = []
    out_path = None
    if out is not None:
        from ctdkit._files import make_output_folder  # a file of that name: one-line error

        out_path = make_output_folder(out)
        if not overwrite:  # an earlier run's results are not replaced silently
            from ctdkit._files import check_output

            for name in ("results.json", "REPORT.md"):
                check_output(out_path / name, overwrite=False)
    bar = tqdm(chosen, desc="reproduce", unit="step", disable=not show, file=sys.stderr)
    for _, func in bar:
        ts = time.perf_counter()
        res = func(ctx)
        bar.set_postfix_str(res.name[:40])
        if out_path is not None:
            files += _write_figures(res.figures, out_path)
        results.append(_with_seconds(res, time.perf_counter() - ts))
    result = ReproduceResult(
        tuple(results),
        time.perf_counter() - t0,
        None if data_path is None else str(data_path),
        tuple(files),
    )
    if out_path is not None:
        import json

        from ctdkit._files import write_text_atomic  # atomic: never a half-written report

        text = json.dumps(jsonable(result.to_dict()), indent=2, ensure_ascii=False) + "\n"
        write_text_atomic(out_path / "results.json", text, overwrite=True)
        write_text_atomic(out_path / "REPORT.md", report_markdown(result), overwrite=True)
    return result


def _with_seconds(res: StepResult, seconds: float) -> StepResult:
    from dataclasses import replace

    return replace(res, seconds=seconds)


def _write_figures(figs: Sequence[FigureSpec], out: Path) -> list[str]:
    """Each figure as a PNG (:func:`ctdkit.plot.save` writes atomically)."""
    from ctdkit.plot import plot_figure, save

    paths = []
    for f in figs:
        path = out / f.filename
        save(plot_figure(f), str(path), dpi=90)
        paths.append(str(path))
    return paths
