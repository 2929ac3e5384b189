#!/usr/bin/env bash
# cutblocks benchmark (issue 17): a synthetic N x N-cell DEM window (default 1000 x 1000 = 10^6 cells
# of 10 m) whose whole area is the source, a slip-surface raster on another grid (25 m cells, so
# it is resampled), and two steep joint sets 100 m apart: about 10^4 blocks. Prints the wall
# time and peak memory of cutblocks (GNU time) and its own summary (stage times, block count,
# volume check; DDA_CUT_TIMES: wall and CPU time of each stage of the plane cutter). Target (issue 17):
# cutting 10^4 blocks from 10^6 cells in under 30 s.
#   bench/cutblocks_bench.sh                    # build/bin, N = 1000, spacing 100 m
#   BIN=build-x/bin N=500 SPACING=50 bench/cutblocks_bench.sh
#   SETS="--joint-set 80,30,100 --joint-set 75,120,100 --joint-set 10,200,15" bench/cutblocks_bench.sh
#   KEEP=1 ...                                  # keep the work directory
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
N=${N:-1000}
SPACING=${SPACING:-100}
SETS=${SETS:---joint-set 80,30,$SPACING --joint-set 75,120,$SPACING}
MINVOL=${MINVOL:-1000}
PY=${PYTHON:-/usr/bin/python3}
for t in asc2obj obj2blk cutblocks; do
  [ -x "$BIN/$t" ] || { echo "cutblocks_bench: no $t in $BIN (set BIN=)" >&2; exit 2; }
done
[ -x /usr/bin/time ] || { echo "cutblocks_bench: GNU time missing: apt-get install -y time" >&2; exit 2; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/cutblocks_bench.XXXXXX")
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT

# DEM: N + 1 pixels a side (pixel centres = OBT vertices: N x N cells); slip surface 15-45 m under
# it on a 25 m grid that covers the DEM with a margin.
"$PY" - "$WORK" "$N" <<'PYEOF'
import sys
import numpy as np
from osgeo import gdal, osr
work, n = sys.argv[1], int(sys.argv[2])
srs = osr.SpatialReference(); srs.ImportFromEPSG(2193)
def ground(x, y):
    return 600 + 80 * np.sin(x / 900.0) * np.cos(y / 700.0) + 0.05 * x - 0.03 * y + 5 * np.sin(x / 70.0 + y / 110.0)
x0, y0, dx = 1750000.0, 5910000.0, 10.0
cols = np.arange(n + 1, dtype=np.float64)
xs = x0 + cols[None, :] * dx
ys = y0 + (n - cols[:, None]) * dx
z = ground(xs - x0, ys - y0)
ds = gdal.GetDriverByName("GTiff").Create(work + "/dem.tif", n + 1, n + 1, 1, gdal.GDT_Float32)
ds.SetGeoTransform((x0 - dx / 2, dx, 0.0, y0 + n * dx + dx / 2, 0.0, -dx))
ds.SetProjection(srs.ExportToWkt())
ds.GetRasterBand(1).WriteArray(z.astype(np.float32))
ds = None
c = 25.0
m = int((n * dx + 200) / c) + 1
sx = x0 - 100 + (np.arange(m) + 0.5)[None, :] * c
sy = y0 + n * dx + 100 - (np.arange(m) + 0.5)[:, None] * c
slip = ground(sx - x0, sy - y0) - (30 + 15 * np.sin((sx - x0) / 1300.0) * np.sin((sy - y0) / 1700.0))
ds = gdal.GetDriverByName("GTiff").Create(work + "/slip.tif", m, m, 1, gdal.GDT_Float64)
ds.SetGeoTransform((x0 - 100, c, 0.0, y0 + n * dx + 100, 0.0, -c))
ds.SetProjection(srs.ExportToWkt())
ds.GetRasterBand(1).WriteArray(slip)
ds = None
PYEOF

run() {  # name, command...
  local name=$1; shift
  /usr/bin/time -v -o "$WORK/$name.time" "$@" >"$WORK/$name.out" 2>"$WORK/$name.err" || {
    echo "cutblocks_bench: $name failed:" >&2; cat "$WORK/$name.err" >&2; exit 1; }
  local wall rss cpu
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$WORK/$name.time")
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/$name.time")
  cpu=$(awk -F': ' '/User time|System time/ { s += $2 } END { printf "%.2f", s }' "$WORK/$name.time")
  printf '%-10s wall %8s   cpu %7s s   peak %6d MiB\n' "$name" "$wall" "$cpu" "$(( rss / 1024 ))"
}

echo "cutblocks_bench: ${N} x ${N} cells of 10 m, whole window as the source; joint sets: $SETS; load $(cut -d' ' -f1-3 /proc/loadavg)"
run asc2obj "$BIN/asc2obj" "$WORK/dem.tif" "$WORK/terrain.obj" -q --base-depth 200
run obj2blk "$BIN/obj2blk" "$WORK/terrain.obj" -o "$WORK/terrain.blk" --default-material 2500,5e9,0.3
# Source: the whole window but the outer ring of cells (map extent from the DEM's pixel centres).
E=$(( N * 10 ))
# shellcheck disable=SC2086
export DDA_CUT_TIMES=1
run cutblocks "$BIN/cutblocks" "$WORK/terrain.blk" -o "$WORK/site.blk" \
  --source $((1750000 + 10)) $((5910000 + 10)) $((1750000 + E - 10)) $((5910000 + E - 10)) \
  --slip-raster "$WORK/slip.tif" $SETS --min-volume "$MINVOL" --stats "$WORK/stats.json"
sed 's/^/  /' "$WORK/cutblocks.err"
echo "  stats: $(cat "$WORK/stats.json" | tr -d '\n')"
printf '  site.blk %d MiB\n' "$(( $(stat -c %s "$WORK/site.blk") >> 20 ))"
