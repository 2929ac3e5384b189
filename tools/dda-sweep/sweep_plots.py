#!/usr/bin/env python3
"""CDF plot of a merged sweep (docs/sweep.md): reads OUTDIR/distribution.csv (quantity,value,cdf),
writes OUTDIR/runout_cdf.png: the empirical CDFs of the run-out distance and the travel angle.
Run by `dda-sweep merge` with /usr/bin/python3; usage: sweep_plots.py OUTDIR"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1]
    data = {}
    with open(os.path.join(out, "distribution.csv"), newline="") as f:
        for row in csv.DictReader(f):
            data.setdefault(row["quantity"], []).append((float(row["value"]), float(row["cdf"])))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (q, label) in zip(axes, [("run_out_m", "run-out distance (m)"), ("travel_angle_deg", "travel angle (deg)")]):
        pts = data.get(q, [])
        if pts:
            xs = [p[0] for p in pts]
            ys = [p[1] for p in pts]
            ax.step(xs, ys, where="post")
            ax.plot(xs, ys, "o", ms=3)
        ax.set_xlabel(label)
        ax.set_ylabel("fraction of scenarios <= value")
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.set_title(f"{label.split(' (')[0]} ({len(pts)} scenarios)")
    fig.tight_layout()
    path = os.path.join(out, "runout_cdf.png")
    fig.savefig(path, dpi=100)
    print(path)


if __name__ == "__main__":
    main()
