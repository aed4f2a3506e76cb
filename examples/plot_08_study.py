"""
The study: what accuracy costs in time
======================================

The paper's Figure 13 measured render time against light size, sampling density ``S`` and the light
buffer's granularity ``B``, but not the error. ``lbviz study -o out/study/`` measures both in one
process (about 15 minutes; ``--quick`` is a small version): the paper-like scene at 768 × 768 with the
paper's light buffer, every image compared with the exact ``S = 1`` image, beside the paper's 1987
minutes. It writes ``report.md``, ``results.csv`` and figures; one full run is committed in
``docs/study/``.

This example reads that run's ``results.csv`` (it computes nothing, so it is quick) and plots two of
its answers.
"""

import csv
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.ticker import NullFormatter

# the repository's docs/study/results.csv, from the root or from examples/
root = Path.cwd() if (Path.cwd() / "docs" / "study").is_dir() else Path.cwd().parent
with open(root / "docs" / "study" / "results.csv", newline="", encoding="utf-8") as f:
    rows = [r for r in csv.DictReader(f) if r["part"] == "grid"]
print(f"{len(rows)} renders of the paper's grid (light size x B x S)")

# %%
# Left: the paper's Figure 13 for the medium lights, then and now — seconds here (this project's
# 2-core machine) and the paper's minutes on its 1987 workstation (hollow, where the paper gives
# them). Right: time against error for the light buffer at ``B = 64``, one line per light size, one
# point per ``S`` (the error is the RMS occlusion error against the exact ``S = 1`` image; ``B``
# changes the time, never the image).
fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(12.5, 5.2), constrained_layout=True)
markers = {"1": "o", "16": "s", "64": "^", "128": "D"}
for b, marker in markers.items():
    cells = sorted((int(r["S"]), float(r["seconds"]), r["paper_minutes"]) for r in rows
                   if r["light_size"] == "medium" and r["B"] == b)
    line, = ax0.plot([s for s, _, _ in cells], [t for _, t, _ in cells], marker=marker,
                     label=f"B = {b}" + (" (no light buffer)" if b == "1" else ""))
    paper = [(s, float(m) * 60) for s, _, m in cells if m]
    if paper:
        ax0.plot(*zip(*paper), marker=marker, ls=":", mfc="none", ms=10, color=line.get_color())
ax0.plot([], [], "ko:", mfc="none", ms=10, label="the paper, 1987 (same B)")
ax0.set(xscale="log", yscale="log", xticks=[1, 4, 8, 16], xticklabels=["1", "4", "8", "16"],
        xlabel="sampling density S (strip height)", ylabel="render time (s)",
        title="medium lights: render time, now and in 1987")
ax0.legend(fontsize=8, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.16))

colours = {"point": "#0072B2", "medium": "#E69F00", "large": "#CC79A7"}
for size, colour in colours.items():
    cells = sorted((int(r["S"]), float(r["seconds"]), float(r["rms_occlusion_error"])) for r in rows
                   if r["light_size"] == size and r["B"] == "64")
    ax1.plot([t for _, t, _ in cells], [e for _, _, e in cells], "o-", color=colour, label=f"{size} lights")
    for s, t, e in cells:
        ax1.annotate(f"S={s}", (t, e), textcoords="offset points", xytext=(4, 4), fontsize=8, color=colour)
ax1.set(xscale="log", xticks=[0.2, 0.5, 1, 2, 5], xticklabels=["0.2", "0.5", "1", "2", "5"],
        xlabel="render time (s)", ylabel="RMS occlusion error against S = 1",
        title="B = 64: time against error")
ax1.xaxis.set_minor_formatter(NullFormatter())
ax1.margins(x=0.12)
ax1.legend(fontsize=8)
plt.show()
