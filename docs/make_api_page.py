"""Write docs/api/00_public_api.rst from ``ctdkit._API`` (run after adding a public name).

``tests/test_architecture.py::test_api_page_shows_the_table_grouped`` fails when the page
and the table differ, so this script is the one way the page is made.
"""

from __future__ import annotations

from pathlib import Path

import ctdkit

PAGE = Path(__file__).resolve().parent / "api" / "00_public_api.rst"


def page() -> str:
    text = PAGE.read_text(encoding="utf-8")
    head = text[: text.index(".. currentmodule:: ctdkit")] + ".. currentmodule:: ctdkit\n"
    parts = [head]
    for concept, modules in ctdkit._API.items():
        parts.append(f"\n{concept}\n{'-' * len(concept)}\n\n")
        if concept == "Submodules":
            names = [n for ns in modules.values() for n in ns]
            parts.append("".join(f"* :mod:`ctdkit.{n}`\n" for n in names))
            continue
        parts.append(".. autosummary::\n")
        for names in modules.values():
            parts.append("\n" + "".join(f"   {n}\n" for n in names))
    return "".join(parts)


if __name__ == "__main__":
    PAGE.write_text(page(), encoding="utf-8")
