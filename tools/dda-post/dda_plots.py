#!/usr/bin/python3
"""Pictures of a dda-post output directory (docs/post-outputs.md, png/), drawn with matplotlib.

Usage: /usr/bin/python3 dda_plots.py OUTDIR [--site NAME] [--size PX] [--no-animation]

Reads OUTDIR/summary.json, csv/*.csv, raster/*.tif and vector/landslide.gpkg (GDAL's Python
bindings, Debian python3-gdal) and writes OUTDIR/png/: plan.png, one map per peak raster,
timeseries.png, profile.png and animation.gif (matplotlib's PillowWriter, python3-pil).
Every file is written to a temporary name and renamed. Exit 1 with one line on stderr on error.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar  # noqa: E402
from osgeo import gdal, ogr, osr  # noqa: E402

gdal.UseExceptions()
ogr.UseExceptions()

# raster file -> (title, colour map); the unit comes from the band's metadata
MAPS = [
    ("deposit_thickness", "Final deposit thickness", "viridis"),
    ("peak_thickness", "Peak flow thickness", "viridis"),
    ("peak_speed", "Peak speed", "plasma"),
    ("peak_speed_absolute", "Peak absolute speed (ground motion added)", "plasma"),  # ground motion only
    ("peak_pressure", "Peak impact pressure", "inferno"),
    ("peak_kinetic_energy", "Peak kinetic energy per unit area", "magma"),
    ("arrival_time", "First arrival time", "cividis"),
    ("reach", "Reach", "Reds"),
]


class Grid:
    """A GeoTIFF band: values (NODATA -> NaN), extent in map coordinates, unit, CRS name."""

    def __init__(self, path):
        ds = gdal.Open(path)
        band = ds.GetRasterBand(1)
        self.z = band.ReadAsArray().astype(float)
        nodata = band.GetNoDataValue()
        if nodata is not None:
            self.z[self.z == nodata] = np.nan
        gt = ds.GetGeoTransform()
        self.gt = gt
        self.extent = (gt[0], gt[0] + gt[1] * ds.RasterXSize, gt[3] + gt[5] * ds.RasterYSize, gt[3])
        self.unit = band.GetUnitType() or ""
        srs = osr.SpatialReference(wkt=ds.GetProjection()) if ds.GetProjection() else None
        self.crs = srs.GetName() if srs else "no CRS"
        epsg = srs.GetAuthorityCode(None) if srs else None
        if epsg:
            self.crs += " (EPSG:%s)" % epsg

    def bilinear(self, x, y):
        """Interpolated between the pixel centres (the terrain: one elevation per pixel centre)."""
        fx = (np.asarray(x) - self.gt[0]) / self.gt[1] - 0.5
        fy = (np.asarray(y) - self.gt[3]) / self.gt[5] - 0.5
        ny, nx = self.z.shape
        ok = (fx >= 0) & (fy >= 0) & (fx <= nx - 1) & (fy <= ny - 1)
        c = np.clip(np.floor(fx).astype(int), 0, max(nx - 2, 0))
        r = np.clip(np.floor(fy).astype(int), 0, max(ny - 2, 0))
        u, v = fx - c, fy - r
        c1, r1 = np.minimum(c + 1, nx - 1), np.minimum(r + 1, ny - 1)
        z = ((1 - u) * (1 - v) * self.z[r, c] + u * (1 - v) * self.z[r, c1] + u * v * self.z[r1, c1]
             + (1 - u) * v * self.z[r1, c])
        return np.where(ok, z, np.nan)

    def sample(self, x, y):
        c = np.floor((np.asarray(x) - self.gt[0]) / self.gt[1]).astype(int)
        r = np.floor((np.asarray(y) - self.gt[3]) / self.gt[5]).astype(int)
        ok = (c >= 0) & (r >= 0) & (c < self.z.shape[1]) & (r < self.z.shape[0])
        out = np.full(np.shape(c), np.nan)
        out[ok] = self.z[r[ok], c[ok]]
        return out


def save(fig, path):
    """Writes the figure whole or not at all."""
    tmp = path + ".tmp%d.png" % os.getpid()
    fig.savefig(tmp, dpi=fig.dpi)
    plt.close(fig)
    os.replace(tmp, path)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def hillshade(dem_path):
    """GDAL's hillshade (sun from the north-west, 45 degrees up) as an array in [0, 255]."""
    ds = gdal.DEMProcessing("", dem_path, "hillshade", format="MEM", azimuth=315, altitude=45,
                            computeEdges=True)
    return ds.GetRasterBand(1).ReadAsArray().astype(float)


def nice_step(x):
    if not x > 0:
        return 1.0
    p = 10 ** math.floor(math.log10(x))
    for m in (5, 2, 1):
        if m * p <= x:
            return m * p
    return p


def base_map(ax, dem, shade, site, title):
    """Hillshade, contours, map axes, CRS, scale bar and north arrow on `ax`."""
    ax.imshow(shade, extent=dem.extent, cmap="gray", vmin=0, vmax=255, interpolation="bilinear")
    zmin, zmax = np.nanmin(dem.z), np.nanmax(dem.z)
    step = nice_step((zmax - zmin) / 10) if zmax > zmin else 0
    if step > 0:
        # Levels a hair off the round values: a flat area of an integer DEM lying exactly on a
        # level would otherwise give a speckle of tiny closed contours.
        levels = np.arange(math.ceil(zmin / step) * step, zmax + step, step) + 1e-3 * step
        ny, nx = dem.z.shape
        xs = dem.gt[0] + (np.arange(nx) + 0.5) * dem.gt[1]
        ys = dem.gt[3] + (np.arange(ny) + 0.5) * dem.gt[5]
        cs = ax.contour(xs, ys, dem.z, levels=levels, colors="k", linewidths=0.4, alpha=0.5)
        ax.clabel(cs, cs.levels[::2], fmt=lambda v: "%g" % round(v - 1e-3 * step, 6), fontsize=6)
    ax.set_xlim(dem.extent[0], dem.extent[1])
    ax.set_ylim(dem.extent[2], dem.extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("Easting (m)")
    ax.set_ylabel("Northing (m)")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.tick_params(labelsize=7)
    for lab in ax.get_xticklabels():
        lab.set_rotation(30)
    ax.set_title("%s: %s" % (site, title), fontsize=10)
    ax.text(0.01, 0.01, "%s; contours every %g m" % (dem.crs, step), transform=ax.transAxes, fontsize=6,
            va="bottom", ha="left", bbox=dict(facecolor="white", alpha=0.7, edgecolor="none"))
    width = dem.extent[1] - dem.extent[0]
    bar = nice_step(width / 5)
    ax.add_artist(AnchoredSizeBar(ax.transData, bar, "%g m" % bar, "lower right", pad=0.5, sep=3,
                                  frameon=True, size_vertical=width / 200, fontproperties={"size": 7}))
    ax.annotate("N", xy=(0.95, 0.95), xytext=(0.95, 0.83), xycoords="axes fraction", ha="center",
                va="center", fontsize=10, fontweight="bold",
                arrowprops=dict(facecolor="black", width=3, headwidth=9, headlength=9))


def layer_geoms(gpkg, name):
    ds = ogr.Open(gpkg)
    lyr = ds.GetLayerByName(name)
    out = []
    for f in lyr:
        g = f.GetGeometryRef()
        out.append((g.Clone(), {k: f.GetField(k) for k in f.keys()}))
    return out


def draw_polygons(ax, geoms, **kw):
    for g, _ in geoms:
        polys = [g.GetGeometryRef(i) for i in range(g.GetGeometryCount())] if g.GetGeometryName() == "MULTIPOLYGON" else [g]
        for p in polys:
            ring = p.GetGeometryRef(0)
            pts = np.array(ring.GetPoints())
            ax.fill(pts[:, 0], pts[:, 1], **kw)


def figure(size_px, dem):
    w = dem.extent[1] - dem.extent[0]
    h = dem.extent[3] - dem.extent[2]
    dpi = 100
    aspect = h / w if w > 0 else 1
    fw = size_px / dpi
    return plt.figure(figsize=(fw, max(3.0, fw * aspect * 0.85 + 1.0)), dpi=dpi)


def plan_maps(out, site, size_px, dem, shade, gpkg, ground=False):
    start = layer_geoms(gpkg, "start_footprints")
    final = layer_geoms(gpkg, "final_footprints")
    traj = layer_geoms(gpkg, "trajectories")
    ds = ogr.Open(gpkg)
    obstacles = layer_geoms(gpkg, "obstacles") if ds.GetLayerByName("obstacles") is not None else []
    ds = None
    written = []
    fig = figure(size_px, dem)
    ax = fig.add_subplot(111)
    base_map(ax, dem, shade, site, "start (blue), paths, final (red)" + (", obstacles (grey)" if obstacles else ""))
    draw_polygons(ax, start, facecolor=(0.1, 0.35, 0.8, 0.35), edgecolor=(0.1, 0.35, 0.8), linewidth=0.6)
    for g, _ in traj:
        pts = np.array(g.GetPoints())
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], "k-", linewidth=0.8)
    draw_polygons(ax, final, facecolor=(0.85, 0.15, 0.1, 0.55), edgecolor=(0.55, 0.05, 0.05), linewidth=0.6)
    draw_polygons(ax, obstacles, facecolor=(0.25, 0.25, 0.25, 0.8), edgecolor="k", linewidth=0.6)
    fig.tight_layout()
    save(fig, os.path.join(out, "png", "plan.png"))
    written.append("png/plan.png")
    for name, title, cmap in MAPS:
        path = os.path.join(out, "raster", name + ".tif")
        if not os.path.exists(path) or (name == "peak_speed_absolute" and not ground):
            continue
        g = Grid(path)
        z = np.where(g.z > 0, g.z, np.nan) if name != "arrival_time" else g.z
        fig = figure(size_px, dem)
        ax = fig.add_subplot(111)
        base_map(ax, dem, shade, site, title)
        im = ax.imshow(z, extent=g.extent, cmap=cmap, alpha=0.85, interpolation="nearest")
        cb = fig.colorbar(im, ax=ax, shrink=0.8)
        cb.set_label("%s (%s)" % (title, g.unit), fontsize=8)
        draw_polygons(ax, start, facecolor="none", edgecolor=(0.1, 0.35, 0.8), linewidth=0.5)
        fig.tight_layout()
        save(fig, os.path.join(out, "png", name + ".png"))
        written.append("png/%s.png" % name)
    return written


def frames_from_blocks_csv(out):
    """time -> list of (block, x, y, z, speed), in file order."""
    rows = read_csv(os.path.join(out, "csv", "blocks.csv"))
    frames = {}
    for r in rows:
        frames.setdefault(float(r["time_s"]), []).append(
            (r["block"], float(r["x_m"]), float(r["y_m"]), float(r["z_m"]), float(r["speed_m_s"])))
    return sorted(frames.items())


def timeseries(out, site, summary):
    frames = frames_from_blocks_csv(out)
    energy = read_csv(os.path.join(out, "csv", "energy.csv"))
    mass = {b["name"]: b["mass"] for b in summary["blocks"]}
    t = np.array([f[0] for f in frames])
    vmax = np.array([max(b[4] for b in f[1]) for f in frames])
    vmean = np.array([np.mean([b[4] for b in f[1]]) for f in frames])
    com = np.array([np.sum([[mass[b[0]] * b[1], mass[b[0]] * b[2]] for b in f[1]], axis=0) /
                    sum(mass[b[0]] for b in f[1]) for f in frames])
    travel = np.hypot(com[:, 0] - com[0, 0], com[:, 1] - com[0, 1])
    # front: the farthest block centroid along the main direction (start -> end of the centre of mass)
    d = com[-1] - com[0]
    d = d / np.linalg.norm(d) if np.linalg.norm(d) > 0 else np.array([1.0, 0.0])
    front = np.array([max((b[1] - com[0, 0]) * d[0] + (b[2] - com[0, 1]) * d[1] for b in f[1]) for f in frames])
    te = np.array([float(e["time_s"]) for e in energy])
    fig, axs = plt.subplots(3, 1, figsize=(8, 9), dpi=100, sharex=True)
    axs[0].plot(t, vmax, label="max block speed")
    axs[0].plot(t, vmean, label="mean block speed")
    axs[0].set_ylabel("speed (m/s)")
    axs[0].legend(fontsize=8)
    axs[0].set_title("%s: time series" % site, fontsize=10)
    for key, label in [("kinetic_J", "kinetic"), ("friction_J", "friction (dissipated)"),
                       ("damping_J", "damping (dissipated)"), ("integration_J", "time integration (dissipated)"),
                       ("elastic_J", "elastic"), ("contact_J", "contact springs")]:
        axs[1].plot(te, [float(e[key]) / 1e6 for e in energy], label=label)
    p0 = float(energy[0]["potential_J"])
    axs[1].plot(te, [(p0 - float(e["potential_J"])) / 1e6 for e in energy], "k--", label="potential released")
    axs[1].set_ylabel("energy (MJ)")
    axs[1].legend(fontsize=7, ncol=2)
    axs[2].plot(t, front, label="front (farthest centroid along the main direction)")
    axs[2].plot(t, travel, label="travel of the centre of mass")
    axs[2].set_ylabel("distance (m)")
    axs[2].set_xlabel("time (s)")
    axs[2].legend(fontsize=8)
    for a in axs:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(out, "png", "timeseries.png"))
    return ["png/timeseries.png"], com


def obstacle_forces(out, site):
    """png/obstacle_forces.png: force on each obstacle (fixed block) over time, and its impulse."""
    path = os.path.join(out, "csv", "obstacles.csv")
    if not os.path.exists(path):
        return []
    rows = read_csv(path)
    names = []
    for r in rows:
        if r["obstacle"] not in names:
            names.append(r["obstacle"])
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), dpi=100, sharex=True)
    for n in names:
        rs = [r for r in rows if r["obstacle"] == n]
        t = [float(r["time_s"]) for r in rs]
        axs[0].plot(t, [float(r["force_N"]) / 1e3 for r in rs], label=n)
        axs[1].plot(t, [np.hypot(np.hypot(float(r["impulse_x_N_s"]), float(r["impulse_y_N_s"])),
                                 float(r["impulse_z_N_s"])) / 1e3 for r in rs], label=n)
    axs[0].set_ylabel("contact force (kN)")
    axs[0].set_title("%s: forces on the obstacles (at the frames)" % site, fontsize=10)
    axs[1].set_ylabel("|impulse| (kN s)")
    axs[1].set_xlabel("time (s)")
    for a in axs:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(out, "png", "obstacle_forces.png"))
    return ["png/obstacle_forces.png"]


def profile(out, site, dem, com):
    """Terrain, peak thickness and peak speed along the path of the centre of mass."""
    seg = np.hypot(np.diff(com[:, 0]), np.diff(com[:, 1]))
    s = np.concatenate([[0], np.cumsum(seg)])
    if s[-1] <= 0:
        return []
    peaks = Grid(os.path.join(out, "raster", "peak_thickness.tif"))
    cell = abs(peaks.gt[1])
    # extend the path by 20 % past both ends along its end directions, sampled every half cell
    ext = 0.2 * s[-1]
    d0 = (com[0] - com[min(1, len(com) - 1)])
    d1 = (com[-1] - com[max(len(com) - 2, 0)])
    d0 = d0 / np.linalg.norm(d0) if np.linalg.norm(d0) > 0 else d0
    d1 = d1 / np.linalg.norm(d1) if np.linalg.norm(d1) > 0 else d1
    path = np.vstack([com[0] + d0 * ext, com, com[-1] + d1 * ext])
    seg = np.hypot(np.diff(path[:, 0]), np.diff(path[:, 1]))
    sp = np.concatenate([[0], np.cumsum(seg)])
    ss = np.arange(0, sp[-1], cell / 2)  # half a raster pixel
    x = np.interp(ss, sp, path[:, 0])
    y = np.interp(ss, sp, path[:, 1])
    ss = ss - ext
    zt = dem.bilinear(x, y)
    peak_h = peaks.sample(x, y)
    dep_h = Grid(os.path.join(out, "raster", "deposit_thickness.tif")).sample(x, y)
    peak_v = Grid(os.path.join(out, "raster", "peak_speed.tif")).sample(x, y)
    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=100)
    ax.plot(ss, zt, "k-", label="terrain")
    ax.fill_between(ss, zt, zt + np.nan_to_num(peak_h), color="tab:orange", alpha=0.4, label="peak flow thickness")
    ax.fill_between(ss, zt, zt + np.nan_to_num(dep_h), color="tab:red", alpha=0.7, label="final deposit")
    ax.set_xlabel("distance along the path of the centre of mass (m)")
    ax.set_ylabel("elevation (m)")
    ax.set_title("%s: profile along the main path" % site, fontsize=10)
    ax2 = ax.twinx()
    ax2.plot(ss, peak_v, "b-", linewidth=1, label="peak speed")
    ax2.set_ylabel("peak speed (m/s)", color="b")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, os.path.join(out, "png", "profile.png"))
    return ["png/profile.png"]


def frame_footprints(gpkg):
    """frame number -> list of (block, speed, [rings as N x 2 arrays]) from the frame_footprints layer."""
    ds = ogr.Open(gpkg)
    lyr = ds.GetLayerByName("frame_footprints")
    out = {}
    if lyr is None:
        return out
    for f in lyr:
        g = f.GetGeometryRef()
        polys = [g.GetGeometryRef(i) for i in range(g.GetGeometryCount())] if g.GetGeometryName() == "MULTIPOLYGON" else [g]
        rings = [np.array(p.GetGeometryRef(0).GetPoints())[:, :2] for p in polys if p.GetGeometryCount()]
        out.setdefault(f.GetField("frame"), []).append((f.GetField("block"), f.GetField("speed_m_s"), rings))
    return out


def animation(out, site, size_px, dem, shade, summary, gpkg):
    from matplotlib.animation import PillowWriter
    from matplotlib.collections import PolyCollection

    rows = read_csv(os.path.join(out, "csv", "blocks.csv"))
    frames = {}
    for r in rows:
        frames.setdefault(int(r["frame"]), (float(r["time_s"]), []))[1].append(
            (r["block"], float(r["x_m"]), float(r["y_m"]), float(r["speed_m_s"])))
    frames = sorted(frames.items())
    if len(frames) > 120:  # at most ~120 pictures, always the last
        idx = sorted(set(np.linspace(0, len(frames) - 1, 120).round().astype(int)))
        frames = [frames[i] for i in idx]
    prints = frame_footprints(gpkg)
    vtop = max(max(b[3] for b in f[1][1]) for f in frames) or 1.0
    fig = figure(min(size_px, 900), dem)
    ax = fig.add_subplot(111)
    base_map(ax, dem, shade, site, "block footprints coloured by speed, centroid paths")
    names = [b[0] for b in frames[0][1][1]]
    polys = PolyCollection([], cmap="plasma", edgecolors="k", linewidths=0.4, zorder=5)
    polys.set_clim(0, vtop)
    ax.add_collection(polys)
    cb = fig.colorbar(polys, ax=ax, shrink=0.8)
    cb.set_label("block speed (m/s)", fontsize=8)
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=9,
                    bbox=dict(facecolor="white", alpha=0.8, edgecolor="none"))
    trails = {n: ax.plot([], [], "-", color="k", linewidth=0.5, alpha=0.6, zorder=6)[0] for n in names}
    hist = {n: [] for n in names}
    fig.tight_layout()
    tmp = os.path.join(out, "png", "animation.tmp%d.gif" % os.getpid())
    writer = PillowWriter(fps=10)
    with writer.saving(fig, tmp, dpi=fig.dpi):
        for frame, (t, blocks) in frames:
            verts, speeds = [], []
            for _, v, rings in prints.get(frame, []):
                verts += rings
                speeds += [v] * len(rings)
            polys.set_verts(verts)
            polys.set_array(np.array(speeds))
            for b in blocks:
                hist[b[0]].append((b[1], b[2]))
                p = np.array(hist[b[0]])
                trails[b[0]].set_data(p[:, 0], p[:, 1])
            label.set_text("t = %.2f s" % t)
            writer.grab_frame()
    plt.close(fig)
    os.replace(tmp, os.path.join(out, "png", "animation.gif"))
    return ["png/animation.gif"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir")
    ap.add_argument("--site", default="")
    ap.add_argument("--size", type=int, default=1600)
    ap.add_argument("--no-animation", action="store_true")
    a = ap.parse_args()
    out = a.outdir
    summary_path = os.path.join(out, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("dda_plots: error: %s: %s" % (summary_path, e))
    site = a.site or os.path.basename(os.path.dirname(os.path.abspath(summary["results_file"]))) or "site"
    if summary.get("status") == "interrupted":
        site += " (interrupted run)"
    os.makedirs(os.path.join(out, "png"), exist_ok=True)
    dem_path = os.path.join(out, "raster", "terrain.tif")
    gpkg = os.path.join(out, "vector", "landslide.gpkg")
    written = []
    if os.path.exists(dem_path):
        dem = Grid(dem_path)
        shade = hillshade(dem_path)
        ground = "ground_motion" in summary.get("overall", {})
        written += plan_maps(out, site, a.size, dem, shade, gpkg, ground)
    ts, com = timeseries(out, site, summary)
    written += ts
    written += obstacle_forces(out, site)
    if os.path.exists(dem_path):
        written += profile(out, site, dem, com)
        if not a.no_animation:
            written += animation(out, site, a.size, dem, shade, summary, gpkg)
    for w in written:
        print(os.path.join(out, w))


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # one line, exit 1
        sys.exit("dda_plots: error: %s: %s" % (type(e).__name__, e))
