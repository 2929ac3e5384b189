#!/usr/bin/env bash
# Terrain pipeline benchmark: a synthetic N x N DEM (default 2000 x 2000 cells, 10 m) through
# asc2obj and obj2blk; prints wall time and peak memory of each (GNU time).
# Target (docs/obj2blk.md): both together under 30 s and under 4 GiB.
#   bench/terrain_bench.sh                  # build/bin, 2000 x 2000
#   BIN=build-obj2blk/bin N=1000 bench/terrain_bench.sh
#   N=10000 M=6000 bench/terrain_bench.sh   # N x M cells (issue 14: obj2blk <= 3 GiB, <= 60 s CPU)
#   ASSIMP=1 bench/terrain_bench.sh         # also time obj2blk --reader assimp
#   RUNS=2 ...                              # obj2blk twice
#   KEEP=1 ...                              # keep the work directory
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
N=${N:-2000}
M=${M:-$N}
PY=${PYTHON:-/usr/bin/python3}
[ -x "$BIN/asc2obj" ] && [ -x "$BIN/obj2blk" ] || { echo "terrain_bench: no asc2obj/obj2blk in $BIN (set BIN=)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "terrain_bench: GNU time missing: apt-get install -y time" >&2; exit 2; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/terrain_bench.XXXXXX")
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT

"$PY" - "$WORK/dem.tif" "$((N + 1))" "$((M + 1))" <<'PYEOF'
import sys
import numpy as np
from osgeo import gdal, osr
path, n, m = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])  # pixels: (N + 1) x (M + 1) -> N x M cells
x = np.arange(n, dtype=np.float64)[None, :]
y = np.arange(m, dtype=np.float64)[:, None]
z = 300 + 80 * np.sin(x / 90.0) * np.cos(y / 70.0) + 0.05 * x - 0.03 * y + 5 * np.sin(x / 7.0 + y / 11.0)
ds = gdal.GetDriverByName("GTiff").Create(path, n, m, 1, gdal.GDT_Float32)
ds.SetGeoTransform((1750000.0, 10.0, 0.0, 5920000.0, 0.0, -10.0))
srs = osr.SpatialReference(); srs.ImportFromEPSG(2193)
ds.SetProjection(srs.ExportToWkt())
ds.GetRasterBand(1).WriteArray(z.astype(np.float32))
ds = None
PYEOF

measure() {  # name, command...
  local name=$1; shift
  /usr/bin/time -v -o "$WORK/$name.time" "$@" >"$WORK/$name.out" 2>"$WORK/$name.err" || {
    echo "terrain_bench: $name failed:" >&2; cat "$WORK/$name.err" >&2; exit 1; }
  local wall rss
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$WORK/$name.time")
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/$name.time")
  local user sys
  user=$(sed -n 's/.*User time (seconds): //p' "$WORK/$name.time")
  sys=$(sed -n 's/.*System time (seconds): //p' "$WORK/$name.time")
  printf '%-16s wall %8s   cpu %6.2f s   peak %7.0f MiB\n' "$name" "$wall" "$(echo "$user + $sys" | bc)" "$(echo "$rss / 1024" | bc -l)"
  echo "$wall" >"$WORK/$name.wall"; echo "$rss" >"$WORK/$name.rss"
}
secs() { awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }' "$1"; }

echo "terrain_bench: ${N} x ${M} cells ($(( (N + 1) * (M + 1) )) top vertices, $(( 2 * N * M )) triangles), load $(cut -d' ' -f1-3 /proc/loadavg)"
measure asc2obj "$BIN/asc2obj" "$WORK/dem.tif" "$WORK/terrain.obj" -q
measure obj2blk "$BIN/obj2blk" -v "$WORK/terrain.obj" -o "$WORK/site.blk"
sed -n 's/^obj2blk: terrain [^:]*: /obj2blk          terrain /p' "$WORK/obj2blk.err"  # one pass, or the general reader and why
for run in $(seq 2 "${RUNS:-1}"); do  # RUNS=2: obj2blk once more (the figure twice)
  measure "obj2blk-run$run" "$BIN/obj2blk" "$WORK/terrain.obj" -o "$WORK/site$run.blk"
done
if [ -n "${ASSIMP:-}" ]; then
  measure obj2blk-assimp "$BIN/obj2blk" --reader assimp "$WORK/terrain.obj" -o "$WORK/site-assimp.blk"
  cmp -s "$WORK/site.blk" "$WORK/site-assimp.blk" && echo "obj2blk-assimp: same BLK as the native reader" \
    || echo "obj2blk-assimp: BLK differs from the native reader (single precision)"
fi
total=$(echo "$(secs "$WORK/asc2obj.wall") + $(secs "$WORK/obj2blk.wall")" | bc -l)
peak=$(( $(cat "$WORK/asc2obj.rss") > $(cat "$WORK/obj2blk.rss") ? $(cat "$WORK/asc2obj.rss") : $(cat "$WORK/obj2blk.rss") ))
printf 'total            wall %8.2f s  peak %7.0f MiB   (target < 30 s, < 4096 MiB)  obj %s MiB, blk %s MiB\n' \
  "$total" "$(echo "$peak / 1024" | bc -l)" "$(( $(stat -c %s "$WORK/terrain.obj") >> 20 ))" "$(( $(stat -c %s "$WORK/site.blk") >> 20 ))"
if (( $(echo "$total < 30 && $peak < 4194304" | bc) )); then echo "terrain_bench: within target"; else echo "terrain_bench: OVER target"; fi
