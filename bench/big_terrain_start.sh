#!/usr/bin/env bash
# dda-run's start on a big OBT (issue 14 section 4): a synthetic NCOLS x NROWS BLK (default
# 10,000 x 6,000 cells of 10 m, 60 M top vertices, ~0.5 GB of text) with one 8 m cube resting on it,
# run for one step (read + checks + detector build + one step + results); prints wall, CPU and
# peak RSS (GNU time) with the load average, twice. Target: <= 20 s and <= 3 GiB.
#   bench/big_terrain_start.sh                 # build/bin, 10000 x 6000
#   NCOLS=2000 NROWS=1200 bench/big_terrain_start.sh
#   KEEP=1 ...                                 # keep the work directory (the BLK)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
NCOLS=${NCOLS:-10000}
NROWS=${NROWS:-6000}
RUNS=${RUNS:-2}
PY=${PYTHON:-/usr/bin/python3}
[ -x "$BIN/dda-run" ] || { echo "big_terrain_start: no dda-run in $BIN (set BIN=)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "big_terrain_start: GNU time missing: apt-get install -y time" >&2; exit 2; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/big_terrain_start.XXXXXX")
[ -n "${KEEP:-}" ] || trap 'rm -rf "$WORK"' EXIT

"$PY" - "$WORK/site.blk" "$NCOLS" "$NROWS" <<'PYEOF'
import sys
import numpy as np
path, nc, nr = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
dl = 10.0
y = np.arange(nr + 1, dtype=np.float64) * dl
def column(c):
    x = c * dl
    z = 300 + 0.02 * x - 0.01 * y + 40 * np.sin(x / 900.0) * np.cos(y / 700.0) + 2 * np.sin(x / 70.0 + y / 110.0)
    return np.round(z, 3)
xc, yc = (nc // 2) * dl, (nr // 2) * dl  # the cube sits on the flat-ish cell at the middle
zc = column(nc // 2)[nr // 2]
with open(path, "w") as f:
    f.write("landslide-dda-blk 1\n")
    f.write("material rock\n  density 2500\n  youngs_modulus 5e+09\n  poisson_ratio 0.3\nend\n")
    f.write("contact\n  friction_angle_deg 30\n  cohesion 0\n  normal_stiffness 2e+10\n  shear_stiffness 0\nend\n")
    h = 4.0
    top = zc + 60.0  # well above the terrain: the first step has no contact to close
    v = [(xc - h, yc - h, top), (xc + h, yc - h, top), (xc + h, yc + h, top), (xc - h, yc + h, top)]
    v += [(a, b, top + 2 * h) for a, b, _ in v]
    f.write("block cube\n  material rock\n  vertices 8\n")
    for p in v:
        f.write("    %r %r %r\n" % p)
    f.write("  faces 6\n    3 2 1 0\n    4 5 6 7\n    0 1 5 4\n    1 2 6 5\n    2 3 7 6\n    3 0 4 7\nend\n")
    f.write("terrain terrain\n  material rock\n  grid 0 0 %r %d %d 0 0\n  base_z -1000\n  elevations\n" % (dl, nc, nr))
    for c in range(nc + 1):
        f.write(" ".join(map("{:.3f}".format, column(c).tolist())))
        f.write("\n")
    f.write("end\n")
PYEOF
cat >"$WORK/run.ctl" <<'EOF'
time_step_rule fixed
time_step 1e-3
steps 1
gravity -9.8
EOF

echo "big_terrain_start: ${NCOLS} x ${NROWS} cells ($(( (NCOLS + 1) * (NROWS + 1) )) top vertices), BLK $(( $(stat -c %s "$WORK/site.blk") >> 20 )) MiB"
for run in $(seq 1 "$RUNS"); do
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  /usr/bin/time -v -o "$WORK/time" "$BIN/dda-run" "$WORK/site.blk" "$WORK/run.ctl" -o "$WORK/out.ddr" \
    >"$WORK/out" 2>"$WORK/err" || { echo "big_terrain_start: dda-run failed:" >&2; cat "$WORK/err" >&2; exit 1; }
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$WORK/time")
  user=$(sed -n 's/.*User time (seconds): //p' "$WORK/time")
  sys=$(sed -n 's/.*System time (seconds): //p' "$WORK/time")
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/time")
  printf 'run %d: dda-run %s %s -o out.ddr: wall %s  cpu %.2f s  peak %.0f MiB   (load %s; target <= 20 s, <= 3072 MiB)\n' \
    "$run" site.blk run.ctl "$wall" "$(echo "$user + $sys" | bc)" "$(echo "$rss / 1024" | bc -l)" "$load"
done
