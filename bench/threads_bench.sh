#!/usr/bin/env bash
# Figures of issue 14 sections 1-3 (threads, scale with blocks), each printed with its command and
# the load average before and after, every measurement twice:
#   (1) paper-complex (samples/paper-complex, 132,000 steps by default) with dda-run --threads 1
#       and --threads 2: wall and CPU seconds (GNU time: user + sys), steps/s; the speed-up of 2
#       threads as the ratio of the two walls of one round;
#   (2) many_blocks_bench at MB_COUNTS blocks with --threads MB_THREADS: steps/s and the growth
#       exponent of steps/s in blocks.
# Usage:
#   bench/threads_bench.sh                        # builds build/ (Release) first
#   STEPS=20000 MB_STEPS=100 MB_COUNTS="300 1000" bench/threads_bench.sh
#   NO_BUILD=1 ONLY="1" ...   ROUNDS=2 (measurements of each figure) THREADS="1 2"
# The machine may be shared: CPU seconds and the ratios within one round are the robust figures.
set -euo pipefail
STEPS=${STEPS:-132000}
ROUNDS=${ROUNDS:-2}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
BIN=$BUILD/bin
cd "$ROOT"
THREADS=${THREADS:-1 2}
MB_STEPS=${MB_STEPS:-200}
MB_COUNTS=${MB_COUNTS:-300 1000 3000 10000}
MB_THREADS=${MB_THREADS:-2}
ONLY=${ONLY:-1 2}
SITE=samples/paper-complex
WORK=$BUILD/bench-run/threads

want() { case " $ONLY " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
load() { cut -d' ' -f1-3 /proc/loadavg; }

echo "threads_bench: $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) CPUs, build $BUILD, load average $(load)"
if [ -z "${NO_BUILD:-}" ]; then
  [ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-2}" --target asc2obj obj2blk cutblocks dda-run many_blocks_bench >/dev/null
fi
[ -x /usr/bin/time ] || { echo "threads_bench: GNU time missing (apt-get install -y time)" >&2; exit 2; }

if want 1; then
  echo
  echo "== (1) paper-complex, $STEPS steps, dda-run --threads N =="
  mkdir -p "$WORK"
  make -s -f Makefile.pipeline SITE=$SITE OUT="$WORK" BIN="$BIN" "$WORK/site.blk" >"$WORK/pipeline.log" 2>&1 ||
    { cat "$WORK/pipeline.log" >&2; exit 1; }
  sed "s/^steps[[:space:]].*/steps $STEPS/" $SITE/run.ctl >"$WORK/run.ctl"
  for round in $(seq "$ROUNDS"); do
    declare -A wall=()
    for t in $THREADS; do
      cmd="$BIN/dda-run $WORK/site.blk $WORK/run.ctl -o $WORK/results-$t.ddr -q --threads $t"
      before=$(load)
      /usr/bin/time -f '%e %U %S %M' -o "$WORK/time-$t" $cmd >"$WORK/dda-run-$t.log" 2>&1 ||
        { cat "$WORK/dda-run-$t.log" >&2; exit 1; }
      read -r w u s m <"$WORK/time-$t"
      wall[$t]=$w
      printf 'round %s: %s\n  wall %.2f s, CPU %.2f s (user %.2f + sys %.2f), %.0f steps/s wall, peak %d MiB; load average %s before, %s after\n' \
        "$round" "$cmd" "$w" "$(echo "$u + $s" | bc -l)" "$u" "$s" "$(echo "$STEPS / $w" | bc -l)" "$((m / 1024))" \
        "$before" "$(load)"
    done
    first=${THREADS%% *}
    for t in $THREADS; do
      [ "$t" = "$first" ] && continue
      printf 'round %s: wall(--threads %s) / wall(--threads %s) = %.2f\n' "$round" "$first" "$t" \
        "$(echo "${wall[$first]} / ${wall[$t]}" | bc -l)"
    done
    if [ -n "${first:-}" ]; then
      for t in $THREADS; do
        cmp -s <(grep -v '"type":"end"' "$WORK/results-$first.ddr" | sed 's/"threads":[0-9]*//') \
          <(grep -v '"type":"end"' "$WORK/results-$t.ddr" | sed 's/"threads":[0-9]*//') &&
          echo "round $round: results of --threads $t identical to --threads $first (apart from settings.threads and the end line)" ||
          echo "round $round: results of --threads $t DIFFER from --threads $first"
      done
    fi
  done
fi

if want 2; then
  echo
  echo "== (2) many_blocks_bench, $MB_STEPS steps, --threads $MB_THREADS =="
  for round in $(seq "$ROUNDS"); do
    # shellcheck disable=SC2086
    cmd="$BIN/many_blocks_bench --steps $MB_STEPS --threads $MB_THREADS --validate-max 0 $MB_COUNTS"
    echo "round $round: $cmd (load average $(load))"
    $cmd
  done
fi
echo
echo "threads_bench: done, load average $(load)"
