#!/usr/bin/env python3
"""Pictures of a merged sweep (docs/sweep.md): OUTDIR/runout_cdf.png, the empirical CDFs of the
run-out distance and the travel angle (from OUTDIR/distribution.csv: quantity,value,cdf), and a
map per probability raster, OUTDIR/png/<raster>.png (with python3-gdal; skipped without it).
Run by `dda-sweep merge` with /usr/bin/python3; prints the files it wrote.
Usage: sweep_plots.py OUTDIR"""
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
    plt.close(fig)
    print(path)
    maps(out)


def maps(out):
    try:
        from osgeo import gdal
    except ImportError:
        return
    os.makedirs(os.path.join(out, "png"), exist_ok=True)
    for name in sorted(os.listdir(out)):
        if not (name.startswith("probability_") and name.endswith(".tif")):
            continue
        ds = gdal.Open(os.path.join(out, name))
        band = ds.GetRasterBand(1)
        z = band.ReadAsArray()
        x0, dx, _, y0, _, dy = ds.GetGeoTransform()
        extent = [x0, x0 + dx * ds.RasterXSize, y0 + dy * ds.RasterYSize, y0]
        fig, ax = plt.subplots(figsize=(7, 6))
        shown = z.astype(float)
        shown[shown <= 0] = float("nan")  # never: transparent
        im = ax.imshow(shown, extent=extent, vmin=0, vmax=1, cmap="inferno_r", interpolation="nearest")
        fig.colorbar(im, ax=ax, label="probability", shrink=0.8)
        ax.set_title(band.GetDescription() or name, fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.ticklabel_format(useOffset=False, style="plain")
        ax.tick_params(axis="x", labelrotation=30)
        rows, cols = (z > 0).nonzero()
        if len(rows):  # the part ever reached, with a margin of a quarter of its size
            xa, xb = x0 + dx * cols.min(), x0 + dx * (cols.max() + 1)
            yb, ya = y0 + dy * rows.min(), y0 + dy * (rows.max() + 1)
            m = 0.25 * max(xb - xa, yb - ya) + 2 * dx
            ax.set_xlim(max(extent[0], xa - m), min(extent[1], xb + m))
            ax.set_ylim(max(extent[2], ya - m), min(extent[3], yb + m))
        fig.tight_layout()
        path = os.path.join(out, "png", name[:-4] + ".png")
        fig.savefig(path, dpi=100)
        plt.close(fig)
        print(path)


if __name__ == "__main__":
    main()
