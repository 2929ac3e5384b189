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
#   SPREAD=1 bench/rigid_bench.sh        # also each model at time_step x 0.95 and x 1.05 and
#                                        # contact_tolerance x 0.96 and x 1.04: the spread of its own
#                                        # run-out (bench/runout_stats.py), ~4 x as long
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
BLK=$WORK/site.blk
if [ -n "${E_SCALE:-}" ]; then  # scale the landslide material's E (the terrain's does not matter: it is fixed)
  # into its own file: make keeps site.blk when it is up to date, so scaling it in place scaled it
  # again on every bench run (E x 1600 on the second run of E_SCALE=40)
  BLK=$WORK/site-E$E_SCALE.blk
  awk -v f="$E_SCALE" '/^material /{m=$2} m=="rock" && $1=="youngs_modulus"{$0="  youngs_modulus " $2*f} {print}' \
    "$WORK/site.blk" > "$BLK"
  echo "rigid_bench: rock youngs_modulus x $E_SCALE: $(grep -A3 '^material rock' "$BLK" | grep youngs)"
fi
# run NAME MODEL [TIME_STEP_FACTOR CONTACT_TOLERANCE_FACTOR]: one dda-run and its dda-post
run() {
  local name=$1 m=$2 fdt=${3:-1} ftol=${4:-1}
  if [ -n "${STEPS:-}" ]; then
    sed "s/^steps .*/steps $STEPS/" $SITE/run.ctl > "$WORK/$name.ctl"
  else
    sed "s/^steps .*/end_time 26.4/" $SITE/run.ctl > "$WORK/$name.ctl"
  fi
  if [ "$fdt$ftol" != 11 ]; then
    awk -v a="$fdt" -v b="$ftol" '$1=="time_step"{$0="time_step " $2*a} $1=="contact_tolerance"{$0="contact_tolerance " $2*b} {print}' \
      "$WORK/$name.ctl" > "$WORK/$name.ctl.tmp" && mv "$WORK/$name.ctl.tmp" "$WORK/$name.ctl"
  fi
  echo "block_model $m" >> "$WORK/$name.ctl"
  /usr/bin/time -f "%U %S" -o "$WORK/$name.time" "$BIN/dda-run" "$BLK" "$WORK/$name.ctl" -o "$WORK/$name.ddr" -q \
    2> "$WORK/$name.stderr" || { cat "$WORK/$name.stderr" >&2; exit 1; }
  awk '{print $1 + $2}' "$WORK/$name.time" > "$WORK/$name.cpu"
  "$BIN/dda-post" "$WORK/$name.ddr" -o "$WORK/post-$name" --scene "$BLK" --no-vtk --no-png -q
  echo "$name: $(cat "$WORK/$name.cpu") s CPU (load $(cut -d' ' -f1 /proc/loadavg)); warnings: $(grep -c '"type":"warning"' "$WORK/$name.ddr" || true)"
}
run deformable deformable
run rigid rigid
echo "== second run (rigid) against the first (deformable) =="
"$PY" bench/compare_runs.py "$WORK/deformable.ddr" "$WORK/post-deformable" "$(cat "$WORK/deformable.cpu")" \
  "$WORK/rigid.ddr" "$WORK/post-rigid" "$(cat "$WORK/rigid.cpu")"
echo "== run-out statistics (bench/runout_stats.py; P95: 95 % of the mass ran out no further) =="
if [ -z "${SPREAD:-}" ]; then
  "$PY" bench/runout_stats.py deformable="$WORK/post-deformable" rigid="$WORK/post-rigid"
  exit 0
fi
for m in deformable rigid; do
  run $m-dt095 $m 0.95 1; run $m-dt105 $m 1.05 1; run $m-tol096 $m 1 0.96; run $m-tol104 $m 1 1.04
done
for m in deformable rigid; do
  echo "== $m: its own spread (time_step x 0.95, x 1.05; contact_tolerance x 0.96, x 1.04) =="
  "$PY" bench/runout_stats.py $m="$WORK/post-$m" dt095="$WORK/post-$m-dt095" dt105="$WORK/post-$m-dt105" \
    tol096="$WORK/post-$m-tol096" tol104="$WORK/post-$m-tol104"
done
echo "== rigid against deformable, every perturbation (reference: deformable) =="
"$PY" bench/runout_stats.py deformable="$WORK/post-deformable" rigid="$WORK/post-rigid" \
  rigid-dt095="$WORK/post-rigid-dt095" rigid-dt105="$WORK/post-rigid-dt105" \
  rigid-tol096="$WORK/post-rigid-tol096" rigid-tol104="$WORK/post-rigid-tol104"
