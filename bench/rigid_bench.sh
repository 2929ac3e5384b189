#!/usr/bin/env bash
# Rigid against deformable blocks on the paper-complex sample (issue 18): the same scene and run
# control with block_model deformable and rigid, CPU time of each dda-run (GNU time, user +
# system: less inflated by a loaded machine than wall time), the end line's stage seconds, and
# with dda-post the run-out, deposit and energies of both (bench/compare_runs.py).
# Usage:
#   bench/rigid_bench.sh                 # the whole run (end_time 26.4 s, as Table 2), ~3 min
#   STEPS=10000 bench/rigid_bench.sh     # the first STEPS steps only (cost; the deposit is not reached)
#   BUILD=build NO_BUILD=1 ...           # use $BUILD/bin as it is
#   E_SCALE=40 bench/rigid_bench.sh      # the blocks' Young's modulus times 40 (E L >= 100 p: stiff
#                                        # blocks, for which the two models should agree)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
BIN=$BUILD/bin
WORK=$BUILD/bench-run/rigid${E_SCALE:+-E$E_SCALE}
SITE=samples/paper-complex
PY=${PYTHON:-/usr/bin/python3}
echo "rigid_bench: $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) CPUs, build $BUILD, load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [ -z "${NO_BUILD:-}" ]; then
  [ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-2}" --target asc2obj obj2blk cutblocks dda-run dda-post >/dev/null
fi
[ -x /usr/bin/time ] || { echo "rigid_bench: GNU time missing (apt-get install -y time)" >&2; exit 2; }
mkdir -p "$WORK"
make -s -f Makefile.pipeline SITE=$SITE BIN="$BIN" OUT="$WORK" "$WORK/site.blk" >/dev/null
if [ -n "${E_SCALE:-}" ]; then  # scale the landslide material's E (the terrain's does not matter: it is fixed)
  awk -v f="$E_SCALE" '/^material /{m=$2} m=="rock" && $1=="youngs_modulus"{$0="  youngs_modulus " $2*f} {print}' \
    "$WORK/site.blk" > "$WORK/site-stiff.blk" && mv "$WORK/site-stiff.blk" "$WORK/site.blk"
  echo "rigid_bench: rock youngs_modulus x $E_SCALE: $(grep -A3 '^material rock' "$WORK/site.blk" | grep youngs)"
fi
for m in deformable rigid; do
  if [ -n "${STEPS:-}" ]; then
    sed "s/^steps .*/steps $STEPS/" $SITE/run.ctl > "$WORK/$m.ctl"
  else
    sed "s/^steps .*/end_time 26.4/" $SITE/run.ctl > "$WORK/$m.ctl"
  fi
  echo "block_model $m" >> "$WORK/$m.ctl"
  /usr/bin/time -f "%U %S" -o "$WORK/$m.time" "$BIN/dda-run" "$WORK/site.blk" "$WORK/$m.ctl" -o "$WORK/$m.ddr" -q \
    2> "$WORK/$m.stderr" || { cat "$WORK/$m.stderr" >&2; exit 1; }
  awk '{print $1 + $2}' "$WORK/$m.time" > "$WORK/$m.cpu"
  "$BIN/dda-post" "$WORK/$m.ddr" -o "$WORK/post-$m" --scene "$WORK/site.blk" --no-vtk --no-png -q
  echo "$m: $(cat "$WORK/$m.cpu") s CPU; warnings: $(grep -c '"type":"warning"' "$WORK/$m.ddr" || true)"
done
echo "== second run (rigid) against the first (deformable) =="
"$PY" bench/compare_runs.py "$WORK/deformable.ddr" "$WORK/post-deformable" "$(cat "$WORK/deformable.cpu")" \
  "$WORK/rigid.ddr" "$WORK/post-rigid" "$(cat "$WORK/rigid.cpu")"
