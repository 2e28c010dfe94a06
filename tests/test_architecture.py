"""Layering rules (STYLE.md).

Kernels import numpy/scipy only; only ctdkit.plot uses matplotlib; no private name crosses
modules; no import cycle between modules or between the top-level parts of the package;
``import ctdkit`` and ``ctdkit --help`` load nothing heavy.
"""

import ast
import os
import subprocess
import sys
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
    "sensors/slopes",
    "sensors/spacing",
    "qc/kernels",
    "qc/rules",
    "gradient/kernels",
    "thermocline/__init__",
    "thermocline/rows",
    "thermocline/descriptors",
    "thermocline/models",
    "thermocline/guess",
    "thermocline/solver",
    "thermocline/cubic",
    "thermocline/batch",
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


# --- private names and import cycles ----------------------------------------------------

#: Tolerated private imports across modules: none (#18).  Each entry would be
#: (importing module, imported private thing); the test fails on an entry that no longer
#: occurs, so the list cannot go stale.
PRIVATE_ALLOWED: set[tuple[str, str]] = set()
#: Cycles between top-level parts of ctdkit that are tolerated (sorted member tuples): none.
CYCLES_ALLOWED: set[tuple[str, ...]] = set()


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(name: str) -> bool:
    p = PKG.parent.joinpath(*name.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _is_private(part: str) -> bool:
    return part.startswith("_") and not part.startswith("__")


def _ctdkit_imports(path: Path):
    """(target module, imported name or None, bound name) of every ctdkit import, any depth."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "ctdkit":
                    yield a.name, None, a.asname
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "ctdkit":
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                if _is_module(sub):
                    yield sub, None, a.asname or a.name
                else:
                    yield node.module, a.name, a.asname or a.name


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _private_uses(module: str, path: Path):
    """Private names of other ctdkit modules that ``module`` imports or reads as attributes."""
    bound = {}  # local name -> ctdkit module it is bound to
    for target, name, alias in _ctdkit_imports(path):
        if name is not None and _is_private(name):
            yield f"{target}.{name}"
        if name is None and alias:
            bound[alias] = target
        parts = target.split(".")
        for i, part in enumerate(parts):  # a private module, used from outside its package
            parent = ".".join(parts[:i])
            if _is_private(part) and not (module == parent or module.startswith(parent + ".")):
                yield target
                break
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in bound
            and _is_private(node.attr)
            and bound[node.value.id] != module
        ):
            yield f"{bound[node.value.id]}.{node.attr}"
        elif (  # attribute use through a private module: esc._kernel.P
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in bound
            and any(_is_private(p) for p in bound[node.value.id].split("."))
            and not module.startswith(bound[node.value.id].rsplit("._", 1)[0] + ".")
        ):
            yield f"{bound[node.value.id]}.{node.attr}"


def _private_imports() -> set[tuple[str, str]]:
    return {(m, used) for m, p in MODULES.items() for used in _private_uses(m, p)}


def test_no_private_name_crosses_modules():
    found = _private_imports()
    new = sorted(found - PRIVATE_ALLOWED)
    assert not new, (
        f"private names used across modules (make them public in their home, or move them): {new}"
    )
    stale = sorted(PRIVATE_ALLOWED - found)
    assert not stale, f"fixed, delete from PRIVATE_ALLOWED: {stale}"


def test_private_rule_catches_the_habit(tmp_path, monkeypatch):
    # the checker itself: a private name, a private attribute and a private module are found
    src = (
        "from ctdkit.analytic import _cap\n"
        "from ctdkit import analytic\n"
        "import ctdkit.esc._kernel as k\n"
        "def f():\n"
        "    return analytic._cap, analytic.ParabolaProfile, k.P\n"
    )
    path = tmp_path / "probe.py"
    path.write_text(src, encoding="utf-8")
    used = set(_private_uses("ctdkit.probe", path))
    assert used == {
        "ctdkit.analytic._cap",
        "ctdkit.esc._kernel",
        "ctdkit.esc._kernel.P",
    }


def _cycles(graph: dict[str, set[str]]) -> list[tuple[str, ...]]:
    """Strongly connected components with more than one member (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[tuple[str, ...]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(tuple(sorted(comp)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _import_graph(level: str) -> dict[str, set[str]]:
    """Imports between ctdkit modules (``level='module'``) or top-level parts ('part').

    Every import counts, also those inside functions (a lazy import is still a
    dependency).  ``ctdkit`` itself (the lazy umbrella, which imports nothing) is left out.
    """
    graph: dict[str, set[str]] = {}
    for m, p in MODULES.items():
        for target, _, _ in _ctdkit_imports(p):
            a, b = (m, target) if level == "module" else (m.split(".")[1:2], target.split(".")[1:2])
            if level == "part":
                if not a or not b or a == b:
                    continue
                a, b = a[0], b[0]
            if b != "ctdkit" and a != b:
                graph.setdefault(a, set()).add(b)
    return graph


def test_no_import_cycles():
    assert _cycles(_import_graph("module")) == []
    parts = set(_cycles(_import_graph("part")))
    assert parts - CYCLES_ALLOWED == set(), "import cycle between parts of ctdkit"
    assert CYCLES_ALLOWED - parts == set(), "fixed, delete from CYCLES_ALLOWED"


def test_cycle_finder_finds_cycles():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e2"}, "e2": {"e"}}
    assert sorted(_cycles(graph)) == [("a", "b", "c"), ("e", "e2")]


# --- a light import and a fast command line ----------------------------------------------

HEAVY_AT_IMPORT = ("numba", "scipy.optimize", "scipy.ndimage", "matplotlib", "dask", "xarray")


def _python(code: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(PKG.parent)}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_import_ctdkit_loads_nothing_heavy():
    code = (
        "import sys, ctdkit\n"
        f"print(sorted(m for m in {HEAVY_AT_IMPORT!r} if m in sys.modules))\n"
        "print(hasattr(ctdkit, 'make_profile'), 'replay' in dir(ctdkit))\n"
    )
    lines = _python(code).splitlines()
    assert lines[0] == "[]", f"import ctdkit loads {lines[0]}"
    assert lines[1] == "True True"


def test_accessor_registered_when_xarray_comes_later_and_numba_loads_at_first_call():
    code = (
        "import sys, ctdkit, numpy as np, xarray as xr\n"
        "print(hasattr(xr.Dataset, 'ctd'))\n"
        "z = np.arange(0.0, 40.0, 0.1)\n"
        "ds = ctdkit.make_profile(depth=z, temperature=15 - 5 * np.tanh((z - 20.3) / 3))\n"
        "print('numba' in sys.modules, 'scipy.optimize' in sys.modules)\n"
        "g = ds.ctd.despike().ctd.gradient('bin')\n"
        "from ctdkit._numba import numba_available\n"
        "print(('numba' in sys.modules) == numba_available(), float(g['z_max_gradient']))\n"
    )
    lines = _python(code).splitlines()
    assert lines[:2] == ["True", "False False"]
    compiled_when_available, z_max = lines[2].split()
    assert compiled_when_available == "True"
    # the steepest pair of 1 m bins straddles the tanh centre (20.3 m); labelled at the mean
    # depth of their samples, 19.95 m
    assert float(z_max) == pytest.approx(19.95, abs=1e-9)


def test_cli_help_imports_no_subcommand_module():
    code = (
        "import sys, contextlib, io\n"
        "from ctdkit.cli import main\n"
        "for argv in (['--help'], ['fit', '--help']):\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        try:\n"
        "            main(argv)\n"
        "        except SystemExit:\n"
        "            pass\n"
        "    print(sorted(m for m in sys.modules if m.startswith('ctdkit.cli.')),\n"
        "          'xarray' in sys.modules)\n"
    )
    first, second = _python(code).splitlines()
    assert first == "[] False"
    assert second.startswith("['ctdkit.cli._common', 'ctdkit.cli.fit'] ")


def test_lazy_names_resolve():
    import ctdkit

    assert len(ctdkit.__all__) == len(set(ctdkit.__all__)), "a name is exported twice"
    for name in ctdkit.__all__:
        assert getattr(ctdkit, name) is not None, name
    assert set(ctdkit.__all__) <= set(dir(ctdkit))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        ctdkit.nope  # noqa: B018


def test_api_page_shows_the_table_grouped():
    # docs/api/00_public_api.rst lists ctdkit.__all__ by concept, in the order of ctdkit._API
    import re

    import ctdkit

    text = (PKG.parent / "docs" / "api" / "00_public_api.rst").read_text(encoding="utf-8")
    sections = re.split(r"\n([^\n]+)\n-+\n", text)[1:]
    shown = {
        title: re.findall(r"^   (\w+)$|^\* :mod:`ctdkit\.(\w+)`$", body, flags=re.M)
        for title, body in zip(sections[::2], sections[1::2], strict=True)
    }
    shown = {t: [a or b for a, b in names] for t, names in shown.items()}
    expected = {c: [n for names in mods.values() for n in names] for c, mods in ctdkit._API.items()}
    assert list(shown) == list(expected)
    assert shown == expected
