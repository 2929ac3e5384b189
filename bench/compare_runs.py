#!/usr/bin/env python3
"""Compares two dda-run results of one scene (rigid against deformable blocks, issue 18): run-out,
centre-of-mass travel, deposit (dda-post's deposit thickness raster: volume, footprint overlap,
centre) and energies, each as the second run's relative difference from the first; and the
cost: CPU seconds (given) and the end line's stage seconds.

    compare_runs.py A.ddr A_post/ A_cpu_s B.ddr B_post/ B_cpu_s

A_post/ and B_post/ are dda-post output folders (summary.json, raster/deposit_thickness.tif).
Prints plain text; exit 0. Needs Debian's python3 (numpy, gdal): /usr/bin/python3.
"""
import json
import sys

import numpy as np


def last(path, kind):
    out = None
    for line in open(path):
        if f'"type":"{kind}"' in line:
            out = json.loads(line)
    return out


def deposit(post):
    from osgeo import gdal
    ds = gdal.Open(f"{post}/raster/deposit_thickness.tif")
    a = ds.GetRasterBand(1).ReadAsArray().astype(float)
    nd = ds.GetRasterBand(1).GetNoDataValue()
    if nd is not None:
        a[a == nd] = 0
    g = ds.GetGeoTransform()
    cell = abs(g[1] * g[5])
    rows, cols = np.indices(a.shape)
    vol = a.sum() * cell
    cx = g[0] + g[1] * ((cols + 0.5) * a).sum() / a.sum()
    cy = g[3] + g[5] * ((rows + 0.5) * a).sum() / a.sum()
    return a > 0.01, vol, np.array([cx, cy])


def main():
    a_ddr, a_post, a_cpu, b_ddr, b_post, b_cpu = sys.argv[1:7]
    runs = []
    for ddr, post, cpu in ((a_ddr, a_post, a_cpu), (b_ddr, b_post, b_cpu)):
        s = json.load(open(f"{post}/summary.json"))
        runs.append({"ddr": ddr, "summary": s, "cpu": float(cpu), "frame": last(ddr, "frame"), "end": last(ddr, "end"),
                     "deposit": deposit(post)})
    A, B = runs

    def rel(x, y):
        return f"{100 * (y / x - 1):+.2f} %"

    print(f"{'':34s} {'first':>14s} {'second':>14s} {'difference':>12s}")

    def row(name, x, y, unit=""):
        print(f"{name:34s} {x:14.6g} {y:14.6g} {rel(x, y):>12s} {unit}")

    oa, ob = A["summary"]["overall"], B["summary"]["overall"]
    row("simulated time (s)", A["end"]["time"], B["end"]["time"])
    row("run-out, farthest block (m)", oa["run_out"]["value"], ob["run_out"]["value"])
    row("centre of mass, horizontal (m)", oa["centre_of_mass"]["horizontal_travel"], ob["centre_of_mass"]["horizontal_travel"])
    row("centre of mass, drop (m)", oa["centre_of_mass"]["vertical_drop"], ob["centre_of_mass"]["vertical_drop"])
    row("largest speed (m/s)", oa["max_speed"]["value"], ob["max_speed"]["value"])
    ma, va, ca = A["deposit"]
    mb, vb, cb = B["deposit"]
    row("deposit volume (m3)", va, vb)
    iou = (ma & mb).sum() / max((ma | mb).sum(), 1)
    print(f"{'deposit footprint overlap (IoU)':34s} {iou:14.4f}   (thickness > 1 cm)")
    print(f"{'deposit centres apart (m)':34s} {np.linalg.norm(ca - cb):14.4f}   "
          f"({100 * np.linalg.norm(ca - cb) / oa['centre_of_mass']['horizontal_travel']:.2f} % of the travel)")
    ea, eb = A["frame"]["energy"], B["frame"]["energy"]
    released = -(ea["potential"] - last_first(A["ddr"])["energy"]["potential"])
    for k in ("kinetic", "potential", "friction", "damping", "integration", "total"):
        d = eb[k] - ea[k]
        print(f"{'energy ' + k + ' (J)':34s} {ea[k]:14.6g} {eb[k]:14.6g} {100 * d / released:+11.2f} % of the released")
    print(f"{'CPU (s)':34s} {A['cpu']:14.4g} {B['cpu']:14.4g}   speed-up {A['cpu'] / B['cpu']:.2f} x")
    print(f"{'CPU per simulated second (s)':34s} {A['cpu'] / A['end']['time']:14.4g} {B['cpu'] / B['end']['time']:14.4g}"
          f"   speed-up {(A['cpu'] / A['end']['time']) / (B['cpu'] / B['end']['time']):.2f} x")
    print(f"{'steps, attempts':34s} {A['end']['steps']:>7d}{A['end']['attempts']:>7d} {B['end']['steps']:>7d}{B['end']['attempts']:>7d}")
    for k, v in A["end"]["stage_seconds"].items():
        w = B["end"]["stage_seconds"].get(k, 0)
        print(f"{'stage ' + k + ' (wall s)':34s} {v:14.4g} {w:14.4g}   {'' if not w else f'{v / w:.2f} x'}")


def last_first(path):
    for line in open(path):
        if '"type":"frame"' in line:
            return json.loads(line)


if __name__ == "__main__":
    main()
