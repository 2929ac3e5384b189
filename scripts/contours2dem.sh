#!/bin/sh
# contours2dem: contour lines (any OGR vector format: GeoPackage, Shapefile, GeoJSON, DXF, ...) ->
# DEM raster (GeoTIFF .tif or ESRI ASCII grid .asc), keeping the CRS. Stage 1 of the pipeline
# (paper Fig. 6: contour map -> ASCII raster).
#
#   contours2dem.sh IN.gpkg OUT.tif [--attr ELEV] [--cell-size 10] [--layer NAME]
#                   [--extent XMIN YMIN XMAX YMAX] [--max-gap M] [--gaps mark|clip|keep] [-q]
#   IN '-': standard input, for a single-file format (GeoPackage, GeoJSON, FlatGeobuf, ...; not a
#   Shapefile); OUT '-': a GeoTIFF on standard output (contours2dem.sh c.gpkg - | asc2obj - -).
#
# Interpolation: GDAL's linear gridding (Delaunay triangulation of all contour vertices, linear inside
# each triangle; gdal_grid -a linear). Measured on the Maunga Whau DEM (tests/test_contours.cpp):
# contours at h = 10 m -> RMSE 0.12 h, max 0.70 h; h = 5 m -> RMSE 0.15 h, max 0.80 h, inside the
# contours' convex hull. Summits and crater floors come out flat at the innermost contour level (the
# true surface there lies between that level and the next, so the error there stays below h).
# Pixels outside the convex hull of the contour vertices are NODATA (-9999). Gaps in the data that
# reach its edge (a non-convex data edge, a missing sheet: pixels farther than 3 cells from every
# contour line whose far region connects to the outside of the hull) are extrapolated over long
# triangles, errors of several intervals; regions the lines enclose (summits, crater floors) are
# flat interiors within one interval, and are not gaps. --gaps mark (default) writes the support
# mask OUT-stem.support.tif beside the DEM (1 supported, 0 gap, 255 outside the hull) and says how
# many pixels are gaps; --gaps clip sets them to NODATA; --gaps keep does neither. --max-gap M (map
# units) sets every pixel farther than M from every line to NODATA, gap or flat interior.
#
# --attr: the elevation attribute; without it the Z coordinate of the vertices is used (DXF); 2-D
#   lines without --attr are refused, listing the layer's attributes.
# --cell-size: square cells (map units, metres), default 10. The grid's pixel edges are aligned to
#   multiples of the cell size and cover the contours' extent (or --extent).
# Exit codes: 0 ok, 1 bad input (one-line message naming the file), 2 usage. No output on error.
set -u
prog=contours2dem
usage() {
  echo "$prog: usage error: $1 (usage: $prog IN|- OUT.tif|OUT.asc|- [--attr NAME] [--cell-size M] [--layer NAME] [--extent XMIN YMIN XMAX YMAX] [--max-gap M] [--gaps mark|clip|keep] [-q])" >&2
  exit 2
}
fail() {
  echo "$prog: error: $1" >&2
  exit 1
}
in="" out="" attr="" cell=10 layer="" extent="" quiet=0 gap="" gaps=mark
while [ $# -gt 0 ]; do
  case "$1" in
    --help|-h)
      # the header comment, up to its first line of code (a fixed line range cut it short or
      # printed the 'set -u' after it as the header grew)
      awk 'NR == 1 { next } /^#/ { sub(/^# ?/, ""); print; next } { exit }' "$0"
      exit 0 ;;
    --version) echo "$prog (landslide-dda) 0.1.0"; exit 0 ;;
    --attr) [ $# -ge 2 ] || usage "--attr needs a value"
      case "$2" in -*) usage "--attr needs an attribute name, got '$2' (omit --attr for contours with Z coordinates)" ;; esac
      attr="$2"; shift 2 ;;
    --cell-size) [ $# -ge 2 ] || usage "--cell-size needs a value"; cell="$2"; shift 2 ;;
    --layer) [ $# -ge 2 ] || usage "--layer needs a value"; layer="$2"; shift 2 ;;
    --max-gap) [ $# -ge 2 ] || usage "--max-gap needs a value"; gap="$2"; shift 2 ;;
    --gaps) [ $# -ge 2 ] || usage "--gaps needs mark, clip or keep"
      case "$2" in mark|clip|keep) gaps="$2" ;; *) usage "--gaps '$2': expected mark, clip or keep" ;; esac; shift 2 ;;
    --extent) [ $# -ge 5 ] || usage "--extent needs 4 values"; extent="$2 $3 $4 $5"; shift 5 ;;
    -q|--quiet) quiet=1; shift ;;
    -?*) usage "unknown option $1" ;;
    *) if [ -z "$in" ]; then in="$1"; elif [ -z "$out" ]; then out="$1"; else usage "extra argument $1"; fi; shift ;;
  esac
done
[ -n "$in" ] && [ -n "$out" ] || usage "needs IN and OUT"
echo "$cell" | grep -Eq '^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$' || usage "--cell-size '$cell' is not a positive number"
awk "BEGIN{exit !($cell > 0)}" || usage "--cell-size must be > 0"
[ -n "$gap" ] || gap=0
echo "$gap" | grep -Eq '^[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?$' || usage "--max-gap '$gap' is not a number >= 0"
case "$out" in
  *.tif|*.tiff|*.TIF|*.TIFF) fmt=GTiff ;;
  *.asc|*.ASC) fmt=AAIGrid ;;
  -) fmt=GTiff ;;
  *) usage "OUT must end in .tif or .asc, or be - (a GeoTIFF on standard output)" ;;
esac
if [ "$out" = - ]; then dir=${TMPDIR:-/tmp}; else dir=$(dirname -- "$out"); fi
[ -d "$dir" ] && [ -w "$dir" ] || fail "$out: output directory does not exist or is not writable"
tmp=$(mktemp -d "$dir/.contours2dem.XXXXXX") || fail "$out: cannot create a temporary directory"
trap 'rm -rf "$tmp"' EXIT INT TERM
name=$in  # the input's name in messages
if [ "$in" = - ]; then
  name="<stdin>"
  in="$tmp/stdin"
  cat > "$in" || fail "<stdin>: cannot read standard input"
  [ -s "$in" ] || fail "<stdin>: empty: no contours on standard input"
fi
[ -e "$in" ] || fail "$name: no such file"
info=$(ogrinfo -ro -so -al ${layer:+"$layer"} "$in" 2>&1 >/dev/null | head -1)
if [ -n "$layer" ]; then
  summary=$(ogrinfo -ro -so "$in" "$layer" 2>/dev/null) || fail "$name: no layer '$layer' (or not a vector file OGR can read)"
else
  summary=$(ogrinfo -ro -so -al "$in" 2>/dev/null) || fail "$name: not a vector file OGR can read${info:+ ($info)}"
  nlayers=$(printf '%s\n' "$summary" | grep -c '^Layer name:')
  [ "$nlayers" -ge 1 ] || fail "$name: no vector layer"
  layer=$(printf '%s\n' "$summary" | sed -n 's/^Layer name: //p' | head -1)
  [ "$nlayers" -eq 1 ] || { [ $quiet = 1 ] || echo "$prog: note: $name: $nlayers layers, using '$layer' (choose with --layer)" >&2; }
  summary=$(ogrinfo -ro -so "$in" "$layer" 2>/dev/null)
fi
count=$(printf '%s\n' "$summary" | sed -n 's/^Feature Count: //p' | head -1)
[ -n "$count" ] && [ "$count" -gt 0 ] || fail "$name: layer '$layer' has no features"
attributes=$(printf '%s\n' "$summary" | sed -n 's/^\([A-Za-z_][A-Za-z0-9_]*\): \(Integer\|Integer64\|Real\|String\|Date\).*/\1/p' | tr '\n' ' ' | sed 's/ $//')
if [ -n "$attr" ]; then
  printf '%s\n' "$summary" | grep -Eq "^$attr: (Integer|Integer64|Real)" ||
    fail "$name: layer '$layer': no numeric attribute '$attr' (attributes: ${attributes:-none})"
else
  # Without --attr the elevations are the vertices' Z: refuse lines that have none (they would
  # grid to a flat 0 m DEM). A layer of unknown type (DXF) is judged by its first feature.
  gtype=$(printf '%s\n' "$summary" | sed -n 's/^Geometry: //p' | head -1)
  case "$gtype" in
    *3D*|*25D*|*" Z"*|*" ZM"*) has_z=1 ;;
    Unknown*|"") has_z=0
      ogrinfo -ro -q "$in" "$layer" -limit 1 2>/dev/null | grep -Eq '^ *[A-Z]+ ?Z[M]? \(|^ *[A-Z]+ \(\(?[-0-9.e+]+ [-0-9.e+]+ [-0-9.e+]+' && has_z=1 ;;
    *) has_z=0 ;;
  esac
  [ "$has_z" = 1 ] ||
    fail "$name: layer '$layer': the contour lines are 2-D (no Z coordinates), so their elevation must come from an attribute: pass --attr NAME (attributes: ${attributes:-none})"
fi
if printf '%s\n' "$summary" | grep -Eq '^(GEOGCRS|GEOGCS)\['; then
  fail "$name: layer '$layer' is in a geographic CRS (degrees); reproject it to a metric CRS first (ogr2ogr -t_srs EPSG:xxxx)"
fi
if [ -z "$extent" ]; then
  extent=$(printf '%s\n' "$summary" | sed -n 's/^Extent: (\([^,]*\), \([^)]*\)) - (\([^,]*\), \([^)]*\)).*/\1 \2 \3 \4/p' | head -1)
  [ -n "$extent" ] || fail "$name: layer '$layer' has no extent"
fi
# Pixel edges on multiples of the cell size, covering the extent.
set -- $(echo "$extent" | awk -v c="$cell" '{
  x0 = c * int($1 / c); if (x0 > $1) x0 -= c
  y0 = c * int($2 / c); if (y0 > $2) y0 -= c
  x1 = c * int($3 / c); if (x1 < $3) x1 += c
  y1 = c * int($4 / c); if (y1 < $4) y1 += c
  nx = int((x1 - x0) / c + 0.5); ny = int((y1 - y0) / c + 0.5)
  if (nx < 2) { nx = 2; x1 = x0 + 2 * c }
  if (ny < 2) { ny = 2; y1 = y0 + 2 * c }
  printf "%.10g %.10g %.10g %.10g %d %d\n", x0, y0, x1, y1, nx, ny }')
[ $# -eq 6 ] || fail "$name: cannot compute the grid extent"
x0=$1 y0=$2 x1=$3 y1=$4 nx=$5 ny=$6
[ $quiet = 1 ] || echo "$prog: $name -> $out: $nx x $ny pixels of $cell, linear gridding of layer '$layer'" >&2
err=$(gdal_grid -q -l "$layer" ${attr:+-zfield "$attr"} -a linear:radius=0:nodata=-9999 \
  -txe "$x0" "$x1" -tye "$y1" "$y0" -outsize "$nx" "$ny" -ot Float64 -of GTiff \
  "$in" "$tmp/grid.tif" 2>&1) || fail "$name: gdal_grid failed: $(echo "$err" | head -1)"
# Support: the linear gridding extrapolates over long Delaunay triangles where the convex hull
# spans a gap in the contours (a data edge that is not convex, a missing sheet): errors of several
# contour intervals there. With --max-gap M, pixels farther than M from every contour line are set
# to NODATA. Off by default: a distance rule also removes flat interior pixels (summits, crater
# floors) far from any line (docs/obt-obj-format.md has the figures).
# The gaps that reach the data's edge (--gaps): pixels farther than 3 cells from every contour line
# whose far region connects to the outside of the hull (or the raster border). A far region that
# the lines enclose (a summit plateau, a crater floor) is a flat interior whose interpolated level
# is within one interval of the truth: not a gap.
if awk "BEGIN{exit !($gap > 0)}" || [ "$gaps" != keep ]; then
  err=$(gdal_rasterize -q -l "$layer" -burn 1 -init 0 -te "$x0" "$y0" "$x1" "$y1" -ts "$nx" "$ny" -ot Byte \
    "$in" "$tmp/lines.tif" 2>&1) || fail "$name: gdal_rasterize failed: $(echo "$err" | head -1)"
  err=$(gdal_proximity.py -q "$tmp/lines.tif" "$tmp/dist.tif" -values 1 -distunits GEO -ot Float32 2>&1) ||
    fail "$name: gdal_proximity failed: $(echo "$err" | head -1)"
fi
if awk "BEGIN{exit !($gap > 0)}"; then
  err=$(gdal_calc.py --quiet -A "$tmp/grid.tif" -B "$tmp/dist.tif" --calc="where(B > $gap, -9999, A)" \
    --NoDataValue=-9999 --type=Float64 --outfile "$tmp/clipped.tif" 2>&1) ||
    fail "$name: gdal_calc failed: $(echo "$err" | head -1)"
  mv -f "$tmp/clipped.tif" "$tmp/grid.tif"
elif [ "$gaps" != keep ]; then
  py=/usr/bin/python3; [ -x "$py" ] || py=python3
  note=$("$py" - "$tmp/grid.tif" "$tmp/dist.tif" "$(awk "BEGIN{print 3 * $cell}")" "$gaps" "$tmp/support.tif" 2>&1 <<'PY'
import sys
import numpy as np
from osgeo import gdal
grid_path, dist_path, far_m, mode, support_path = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5]
ds = gdal.Open(grid_path, gdal.GA_Update)
band = ds.GetRasterBand(1)
z = band.ReadAsArray()
dist_ds = gdal.Open(dist_path)  # kept open while its band is read (GDAL's Python bindings)
dist = dist_ds.GetRasterBand(1).ReadAsArray()
outside = z == -9999
far = (dist > far_m) & ~outside
# Far pixels connected (4-neighbours, through far pixels) to the outside of the hull or the border.
edge = np.zeros_like(far)
edge[0, :] = edge[-1, :] = True
edge[:, 0] = edge[:, -1] = True
grow = outside | edge
reach = np.zeros_like(far)
reach[1:, :] |= grow[:-1, :]
reach[:-1, :] |= grow[1:, :]
reach[:, 1:] |= grow[:, :-1]
reach[:, :-1] |= grow[:, 1:]
reach = (reach | edge) & far
while True:
    nxt = reach.copy()
    nxt[1:, :] |= reach[:-1, :]
    nxt[:-1, :] |= reach[1:, :]
    nxt[:, 1:] |= reach[:, :-1]
    nxt[:, :-1] |= reach[:, 1:]
    nxt &= far
    if (nxt == reach).all():
        break
    reach = nxt
n = int(reach.sum())
share = f"{n} pixels ({100.0 * n / max(1, int((~outside).sum())):.1f} %) lie in a gap of the contours at the data's edge (farther than {far_m:g} m from every line)"
if mode == "clip":
    if n:
        z[reach] = -9999
        band.WriteArray(z)
    print(share + ": set to NODATA" if n else "")
else:
    support = np.where(outside, 255, np.where(reach, 0, 1)).astype(np.uint8)
    out = gdal.GetDriverByName("GTiff").Create(support_path, z.shape[1], z.shape[0], 1, gdal.GDT_Byte, ["COMPRESS=DEFLATE"])
    out.SetGeoTransform(ds.GetGeoTransform())
    out.SetProjection(ds.GetProjection())
    sb = out.GetRasterBand(1)
    sb.WriteArray(support)
    sb.SetNoDataValue(255)
    sb.SetDescription("support: 1 = between contour lines, 0 = gap at the data's edge (extrapolated)")
    out = None
    print(share + ": marked 0 in the support mask beside the DEM (*.support.tif); --gaps clip sets them to NODATA" if n else "")
ds = None
PY
) || fail "$name: the gap check failed: $(echo "$note" | tail -1)"
  [ $quiet = 1 ] || [ -z "$note" ] || echo "$prog: $name: $note" >&2
fi
if [ -e "$tmp/support.tif" ] && [ "$out" != - ]; then
  mv -f "$tmp/support.tif" "${out%.*}.support.tif" || fail "${out%.*}.support.tif: cannot write"
fi
if [ "$fmt" = GTiff ]; then
  err=$(gdal_translate -q -ot Float32 -co COMPRESS=DEFLATE "$tmp/grid.tif" "$tmp/dem.tif" 2>&1) ||
    fail "$out: gdal_translate failed: $(echo "$err" | head -1)"
  if [ "$out" = - ]; then
    cat "$tmp/dem.tif" || fail "<stdout>: cannot write"
  else
    mv -f "$tmp/dem.tif" "$out" || fail "$out: cannot write"
  fi
else
  err=$(gdal_translate -q -of AAIGrid -co DECIMAL_PRECISION=3 "$tmp/grid.tif" "$tmp/dem.asc" 2>&1) ||
    fail "$out: gdal_translate failed: $(echo "$err" | head -1)"
  stem=${out%.*}
  [ ! -e "$tmp/dem.prj" ] || mv -f "$tmp/dem.prj" "$stem.prj" || fail "$stem.prj: cannot write"
  mv -f "$tmp/dem.asc" "$out" || fail "$out: cannot write"
fi
exit 0
