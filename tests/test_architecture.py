"""Layering rules (STYLE.md): kernels import numpy/scipy only; only ctdkit.plot uses matplotlib."""

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "ctdkit"
HEAVY = ("xarray", "pandas", "netCDF4", "matplotlib", "dask")
#: Kernel modules (layer 1-2): arrays in, arrays or dataclasses out.
KERNELS = [
    "_typing",
    "_validation",
    "_numba",
    "exceptions",
    "variables",
    "binning",
    "legs",
    "analytic",
    "slopes",
    "spacing",
    "qc/kernels",
    "qc/rules",
    "gradient/kernels",
    "thermocline",
]


def _top_level_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in tree.body:  # module level only: lazy imports inside functions are allowed
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def _all_imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize("name", KERNELS)
def test_kernels_import_no_heavy_libraries(name):
    path = PKG / f"{name}.py"
    if not path.exists():
        pytest.fail(f"kernel module ctdkit/{name}.py listed in KERNELS does not exist")
    bad = {m for m in _top_level_imports(path) if m.split(".")[0] in HEAVY}
    assert not bad, f"ctdkit/{name}.py imports {sorted(bad)} at module level"


def test_only_plot_imports_matplotlib():
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG)
        if rel.parts[0] == "plot":
            continue
        mods = _all_imports(path)
        assert not any(m.split(".")[0] == "matplotlib" for m in mods), f"{rel} imports matplotlib"
        top = _top_level_imports(path)
        assert not any(m.startswith("ctdkit.plot") for m in top), (
            f"{rel} imports ctdkit.plot eagerly"
        )


def test_package_is_typed():
    # PEP 561 marker: type checkers use ctdkit's annotations
    assert (PKG / "py.typed").is_file()
