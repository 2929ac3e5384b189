#!/usr/bin/python3
"""Build samples/paper-complex/dem.asc: a slope made to match the paper's complex example.

The paper (section 5.2) runs its landslide down a slope about 650 m long and 390 m wide, the mass
starting near the top, travelling to the foot and being stopped there by a slight rise in the
topography. No window of the real Maunga Whau DEM (../maunga-whau) has such a slope with its foot
inside the data, so this script builds one:

  z(x, y) = profile(s) + valley(t) + texture(x, y)

- s = x - X0 is the downslope distance (the slope faces east), t = y - Y_MID the distance across it.
- profile(s): a smooth longitudinal profile given by its slope angle theta(s): a rounded crest,
  an upper slope of THETA_TOP degrees, a concave curve down to a flat foot, then a counter-slope
  rising at THETA_RISE degrees and easing off to a flat crest before the downslope (east) edge.
  Every change of angle is a cosine ramp, so the angle is continuous and the profile smooth.
- valley(t): a shallow lateral valley, VALLEY_DEPTH m higher at the two sides than on the axis
  (parabolic), so that the mass stays in the middle.
- texture(x, y): real relief texture: the Maunga Whau DEM minus a Gaussian-smoothed version of
  itself (sigma TEXTURE_SIGMA m), i.e. its small-scale relief (ridges, gullies, the crater rim),
  resampled (cubic) at the same map coordinates onto the new grid and scaled to a standard
  deviation of TEXTURE_STD m.

Grid: 53 x 32 pixels of 12.5 m (pixel centres = OBT vertices: 52 x 31 cells, 650 m x 387.5 m), in
NZTM2000 like ../maunga-whau/dem.prj, inside the Maunga Whau extent near the old paper-complex
window. Writes dem.asc (2 decimals) and dem.prj next to this script. Needs numpy and GDAL python.
Run: /usr/bin/python3 samples/paper-complex/make_dem.py
"""
import math
import os
import shutil

import numpy as np
from osgeo import gdal

gdal.UseExceptions()

# Grid (map coordinates of pixel centres, NZTM2000).
CELL = 12.5
NCOLS, NROWS = 53, 32                 # pixels; the OBT has 52 x 31 cells
X0 = 1756200.0                        # first pixel centre (west edge, top of the slope)
Y0 = 5916110.0                        # southernmost pixel centre
Y_MID = Y0 + 0.5 * (NROWS - 1) * CELL  # slope axis, 5916303.75

# Longitudinal profile (s in m from the west edge, angles in degrees, descending positive).
Z_FOOT = 100.0        # elevation of the flat foot (m)
THETA_CREST = 8.0     # slope angle at the crest (s = 0)
CREST_END = 40.0      # the angle reaches THETA_TOP here (cosine ramp from the crest)
THETA_TOP = 28.0      # upper slope
CURVE_START = 180.0   # the concave curve to the foot starts here ...
CURVE_END = 320.0     # ... and the slope is flat from here
RISE_START = 370.0    # the counter-slope starts here ...
RISE_FULL = 420.0     # ... and reaches THETA_RISE here ...
RISE_TOP_START = 480.0  # ... the counter-slope eases off from here ...
RISE_TOP = 540.0      # ... and the crest of the rise is flat from here to the east edge
THETA_RISE = 6.0      # counter-slope (rising towards the east)

VALLEY_DEPTH = 8.0    # the sides are this much higher than the axis (m)
TEXTURE_SIGMA = 30.0  # m, Gaussian smoothing whose residual is the texture
TEXTURE_STD = 1.0     # m, standard deviation of the texture on the new grid


def ramp(s, s0, s1, a0, a1):
    """a0 before s0, a1 after s1, a cosine ramp between."""
    u = np.clip((s - s0) / (s1 - s0), 0.0, 1.0)
    return a0 + (a1 - a0) * 0.5 * (1.0 - np.cos(math.pi * u))


def slope_angle(s):
    """Descending slope angle (degrees) at downslope distance s (negative = rising)."""
    s = np.asarray(s, dtype=float)
    th = ramp(s, 0.0, CREST_END, THETA_CREST, THETA_TOP)
    th = np.where(s > CURVE_START, ramp(s, CURVE_START, CURVE_END, THETA_TOP, 0.0), th)
    th = np.where(s > RISE_START, ramp(s, RISE_START, RISE_FULL, 0.0, -THETA_RISE), th)
    th = np.where(s > RISE_TOP_START, ramp(s, RISE_TOP_START, RISE_TOP, -THETA_RISE, 0.0), th)
    return th


def profile(s, ds=0.25):
    """Elevation of the slope axis at downslope distances s (m): the integral of -tan(theta),
    zero slope at the foot elevation Z_FOOT."""
    s_fine = np.arange(0.0, float(np.max(s)) + 2 * ds, ds)
    g = -np.tan(np.radians(slope_angle(s_fine)))
    z = np.concatenate([[0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * ds)])
    z_foot = np.interp(0.5 * (CURVE_END + RISE_START), s_fine, z)
    return np.interp(s, s_fine, z) - z_foot + Z_FOOT


def gaussian_smooth(a, sigma_cells):
    """Separable Gaussian filter, mirror edges (no scipy needed)."""
    r = int(math.ceil(4 * sigma_cells))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_cells) ** 2)
    k /= k.sum()
    p = np.pad(a, r, mode="reflect")
    p = np.apply_along_axis(lambda v: np.convolve(v, k, mode="valid"), 0, p)
    p = np.apply_along_axis(lambda v: np.convolve(v, k, mode="valid"), 1, p)
    return p


def texture(src_path, wkt):
    """Maunga Whau residual relief resampled onto the new grid (m, not yet scaled)."""
    src = gdal.Open(src_path)
    gt = src.GetGeoTransform()
    dem = src.GetRasterBand(1).ReadAsArray().astype(np.float64)
    res = dem - gaussian_smooth(dem, TEXTURE_SIGMA / gt[1])
    mem = gdal.GetDriverByName("MEM").Create("", src.RasterXSize, src.RasterYSize, 1, gdal.GDT_Float64)
    mem.SetGeoTransform(gt)
    mem.SetProjection(wkt)
    mem.GetRasterBand(1).WriteArray(res)
    xmin, ymin = X0 - 0.5 * CELL, Y0 - 0.5 * CELL
    out = gdal.Warp("", mem, format="MEM", outputBounds=(xmin, ymin, xmin + NCOLS * CELL, ymin + NROWS * CELL),
                    width=NCOLS, height=NROWS, resampleAlg="cubic")
    return out.GetRasterBand(1).ReadAsArray().astype(np.float64)  # row 0 = north


def build(here):
    src = os.path.join(here, "..", "maunga-whau", "dem.asc")
    prj = os.path.join(here, "..", "maunga-whau", "dem.prj")
    with open(prj) as f:
        wkt = f.read()
    x = X0 + CELL * np.arange(NCOLS)
    y = Y0 + CELL * np.arange(NROWS)[::-1]  # row 0 = north
    s = x - X0
    t = y - Y_MID
    tex = texture(src, wkt)
    tex = (tex - tex.mean()) * (TEXTURE_STD / tex.std())
    half_width = 0.5 * (NROWS - 1) * CELL
    z = profile(s)[None, :] + VALLEY_DEPTH * (t[:, None] / half_width) ** 2 + tex
    return x, y, z, tex, prj


def write_asc(path, z):
    with open(path, "w") as f:
        f.write(f"ncols        {NCOLS}\nnrows        {NROWS}\n")
        f.write(f"xllcorner    {X0 - 0.5 * CELL:.2f}\nyllcorner    {Y0 - 0.5 * CELL:.2f}\n")
        f.write(f"cellsize     {CELL}\nNODATA_value  -9999.00\n")
        for row in z:
            f.write(" ".join(f"{v:.2f}" for v in row) + "\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    _, _, z, tex, prj = build(here)
    write_asc(os.path.join(here, "dem.asc"), z)
    shutil.copyfile(prj, os.path.join(here, "dem.prj"))
    print(f"dem.asc: {NCOLS} x {NROWS} pixels of {CELL} m, z {z.min():.1f}..{z.max():.1f} m, "
          f"texture {tex.min():.1f}..{tex.max():.1f} m (std {tex.std():.2f})")


if __name__ == "__main__":
    main()
