"""Shared fixtures.  ``shared_data`` is the one way tests reach ../shared/data."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parent.parent


def _find_shared_data() -> Path | None:
    env = os.environ.get("CTDKIT_SHARED_DATA")
    candidates = [Path(env)] if env else []
    candidates += [ROOT.parent / "shared" / "data", ROOT / ".." / ".." / "shared" / "data"]
    for c in candidates:
        if (c / "MANIFEST.md").is_file():
            return c.resolve()
    return None


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Folder of real measured casts (``../shared/data``); fails, never skips, when missing."""
    found = _find_shared_data()
    if found is None:
        pytest.fail(
            "../shared/data (real casts with MANIFEST.md) not found beside the repository; "
            "set CTDKIT_SHARED_DATA to its path"
        )
    return found


@pytest.fixture
def run_cli():
    """Run ``python -m ctdkit ARGS`` in a subprocess; return the CompletedProcess."""
    import subprocess
    import sys

    def _run(*args: str, check: bool = False, timeout: float = 120):
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        return subprocess.run(
            [sys.executable, "-m", "ctdkit", *map(str, args)],
            capture_output=True,
            text=True,
            env=env,
            check=check,
            timeout=timeout,
            stdin=subprocess.DEVNULL,
        )

    return _run


@pytest.fixture
def tanh_casts():
    """``make(n, seed)``: seeded tanh thermoclines (scale 1–8 m, drop 2–8 °C, centre 20–150 m)
    between linear layers on a 1 m grid (0–199 m) with σ = 0.01 °C noise — not the
    six-parameter model's shape.  Returns ``(z, t)``, ``t`` of shape (n, 200)."""
    import numpy as np

    from ctdkit.analytic import SigmoidProfile

    def make(n: int, seed: int):
        rng = np.random.default_rng(seed)
        z = np.arange(200.0)
        prof = SigmoidProfile(
            kind="tanh",
            z0=rng.uniform(20, 150, n)[:, None],
            h=rng.uniform(1.0, 8.0, n)[:, None],
            t0=20.0,
            delta_t=rng.uniform(2, 8, n)[:, None],
            g_mixed=rng.uniform(0, 0.01, n)[:, None],
            g_deep=rng.uniform(0, 0.03, n)[:, None],
        )
        return z, prof.temperature(z[None, :]) + rng.normal(0.0, 0.01, (n, z.size))

    return make
