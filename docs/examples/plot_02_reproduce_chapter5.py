"""
Reproduce chapter 5: how many sensors, how far apart
====================================================

:func:`ctdkit.thesis.reproduce` regenerates the thesis's figures and tables;
here only chapter 5 (table 5.1, fig. 5.3–5.8) with the thesis's 100 noisy
realisations (about a second; ``ctdkit reproduce --only chapter5`` does the same
and writes the PNG files, ``results.json`` and ``REPORT.md``).  Every number
comes with the published value, its tolerance and the computed verdict beside it.
"""

import matplotlib.pyplot as plt

from ctdkit.plot import plot_figure
from ctdkit.thesis import reproduce

result = reproduce(only="chapter5", progress=False)

print(f"{'where':10s} {'quantity':48s} {'ours':>8s} {'thesis':>8s} {'±':>6s}  verdict")
for v in result.values:
    if v.thesis is not None:
        tol = "" if v.tolerance is None else f"{v.tolerance:6.3g}"
        row = f"{v.figure:10s} {v.quantity[:48]:48s} {v.ours:8.3f} {v.thesis:8.3f} {tol:>6s}"
        print(f"{row}  {v.verdict}")

# %%
# The figures are plain data (:class:`~ctdkit.thesis.FigureSpec`);
# :func:`ctdkit.plot.plot_figure` draws them.  Fig. 5.4: the error ratio to
# two sensors — six sensors gain less than 20 %.
specs = {f.number: f for f in result.figures}
plot_figure(specs["5.4"])

# %%
# Fig. 5.7 and 5.8: the mean error of the two-sensor maximum gradient against
# the spacing; the thesis finds 1.75 m (6 m thermocline) and 1.0 m (3.5 m).
fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
plot_figure(specs["5.7"], axes=[axes[0]])
plot_figure(specs["5.8"], axes=[axes[1]])
