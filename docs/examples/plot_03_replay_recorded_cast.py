"""
Replay a recorded cast through ESC
==================================

A vehicle engineer's recipe: take a recorded CTD cast, replay the thesis's
extremum-seeking tracker through it with the recorded-data defaults — the
real-data settings of §7.3 (A1 = 0.1, A2 = 1.25, K_ζ = 3), four profiles
first, the ESC started at the largest measured gradient, limits from the
data's useful range — and look at where it settles.

The example writes its own "recorded" cast — a CSV file of a down and up
cast through a tanh thermocline at 12 m with sensor noise — so it runs
anywhere; when the shared real casts are beside the repository
(``../shared/data/ctd/SBE19plus.cnv``) it replays that Sea-Bird cast instead.
"""

import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

import ctdkit
from ctdkit.esc import ESCConfig, replay
from ctdkit.plot import plot_replay

# the shared casts sit beside the clone: ../shared/data (examples run in docs/examples)
shared = Path(os.environ.get("CTDKIT_SHARED_DATA", "../../../shared/data"))
real = shared / "ctd" / "SBE19plus.cnv"
if real.exists():
    path = real
else:
    rng = np.random.default_rng(1)
    down = np.arange(0.5, 30.0, 0.1)
    z = np.concatenate([down, down[::-1]])
    temp = 18 - 2.5 * np.tanh((z - 12) / 1.5) - 0.02 * z + rng.normal(0, 0.003, z.size)
    path = Path(tempfile.mkdtemp()) / "cast.csv"
    lines = ["time_s,depth_m,temperature_C"]
    lines += [
        f"{0.4 * i:.1f},{zi:.3f},{ti:.4f}" for i, (zi, ti) in enumerate(zip(z, temp, strict=True))
    ]
    path.write_text("\n".join(lines) + "\n")

with warnings.catch_warnings():  # the SBE 19plus file has no position: latitude 45°N
    warnings.simplefilter("ignore", ctdkit.CtdkitWarning)
    cast = ctdkit.read(path)
print(cast)

# %%
# ``replay(cast)`` alone uses these defaults (``ctdkit.esc.recorded``); here the
# step is 10 ms to keep the example quick.
from ctdkit.esc import field_from_dataset  # noqa: E402
from ctdkit.esc.recorded import recorded_config  # noqa: E402

field = field_from_dataset(cast)
cfg = recorded_config(field, ESCConfig(dt=0.01))
r = replay(field, cfg)
s = r.summary()
print(f"mission {s['mission']}, limits {cfg.z_top:g}-{cfg.z_bottom:g} m, {s['duration_s']:g} s")
print(
    f"max-gradient depth {s['z_true_global']:.2f} m; Ẑ_MAF settles at {s['z_hat_maf_final']:.2f} m "
    f"({s['maximum_held']} maximum, converged: {s['converged']})"
)
print(f"gradient tracked {s['gradient_final']:.3f} °C/m; {s['crossings']} crossings, "
      f"{s['energy_J']:.0f} J")  # fmt: skip
plot_replay(r)
