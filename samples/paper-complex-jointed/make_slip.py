#!/usr/bin/python3
"""Build samples/paper-complex-jointed/slip.asc (+ slip.prj): the slip surface under paper-complex's
source area, as a raster in ANOTHER CRS than the DEM's (WGS 84 / UTM zone 60S, EPSG:32760, 5 m
pixels), the way a failure surface from boreholes or a back-analysis may be delivered.

The surface, in the DEM's NZTM2000 coordinates (s = x - 1756200 downslope, t = y - 5916303.75
across the slope, the source at s = 37.5-87.5 m, t = -18.75..18.75 m):

  z(s, t) = Z_TOE - TOE_DEPTH - tan(DIP) (s - S_TOE) + SPOON t^2

a plane dipping DIP degrees down the slope (flatter than the 28 degree ground, so the mass thickens
upslope: about 12 m at the head), TOE_DEPTH below the mean ground at the toe of the source, curved
across the slope like a spoon (shallower at the sides). Where it rises above the ground (the toe's
corners) the mass has no thickness: it daylights there. It is evaluated at the UTM pixel centres
after transforming them to NZTM2000, and covers the source with a 25 m margin.
Needs numpy and GDAL python: /usr/bin/python3 samples/paper-complex-jointed/make_slip.py
"""
import math
import os

import numpy as np
from osgeo import gdal, osr

gdal.UseExceptions()

X0, Y_MID = 1756200.0, 5916303.75
S_TOE = 87.5           # downslope edge of the source (s)
Z_TOE = 183.0          # mean ground elevation along the toe of the source (dem.asc)
TOE_DEPTH = 2.5        # m below it on the axis
DIP = 20.0             # degrees, down the slope (east)
SPOON = 0.01           # 1/m: 3.5 m shallower at the sides of the source (t = +-18.75 m)
SOURCE = (1756237.5, 5916285.0, 1756287.5, 5916322.5)  # xmin ymin xmax ymax (NZTM2000)
MARGIN, PIXEL = 25.0, 5.0


def slip(x, y):
    s, t = x - X0, y - Y_MID
    return Z_TOE - TOE_DEPTH - math.tan(math.radians(DIP)) * (s - S_TOE) + SPOON * t * t


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    nztm, utm = osr.SpatialReference(), osr.SpatialReference()
    nztm.ImportFromEPSG(2193)
    utm.ImportFromEPSG(32760)
    for s in (nztm, utm):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    to_utm = osr.CoordinateTransformation(nztm, utm)
    to_nztm = osr.CoordinateTransformation(utm, nztm)
    # The source with its margin, in UTM: the bounding box of its transformed corners.
    xmin, ymin, xmax, ymax = SOURCE
    corners = [to_utm.TransformPoint(x, y)[:2] for x in (xmin - MARGIN, xmax + MARGIN) for y in (ymin - MARGIN, ymax + MARGIN)]
    e0 = math.floor(min(c[0] for c in corners) / PIXEL) * PIXEL
    e1 = math.ceil(max(c[0] for c in corners) / PIXEL) * PIXEL
    n0 = math.floor(min(c[1] for c in corners) / PIXEL) * PIXEL
    n1 = math.ceil(max(c[1] for c in corners) / PIXEL) * PIXEL
    nx, ny = int(round((e1 - e0) / PIXEL)), int(round((n1 - n0) / PIXEL))
    z = np.zeros((ny, nx))
    for r in range(ny):
        for c in range(nx):
            x, y, _ = to_nztm.TransformPoint(e0 + (c + 0.5) * PIXEL, n1 - (r + 0.5) * PIXEL)
            z[r, c] = slip(x, y)
    mem = gdal.GetDriverByName("MEM").Create("", nx, ny, 1, gdal.GDT_Float64)
    mem.SetGeoTransform((e0, PIXEL, 0.0, n1, 0.0, -PIXEL))
    mem.SetProjection(utm.ExportToWkt())
    mem.GetRasterBand(1).WriteArray(z)
    gdal.GetDriverByName("AAIGrid").CreateCopy(os.path.join(here, "slip.asc"), mem, options=["DECIMAL_PRECISION=3"])
    aux = os.path.join(here, "slip.asc.aux.xml")
    if os.path.exists(aux):
        os.remove(aux)
    print("slip.asc: %d x %d pixels of %g m, UTM 60S, z %.1f..%.1f m" % (nx, ny, PIXEL, z.min(), z.max()))


if __name__ == "__main__":
    main()
