#!/usr/bin/env bash
# All performance figures of the issue "Fast LB-OBT contact detection, many-block landslides at the
# paper's scale, and the benchmark" in one run, plain text with units:
#   (1) the paper-complex sample (samples/paper-complex, Table 2): pipeline up to site.blk, then
#       dda-run on samples/paper-complex/run.ctl: total wall time, time per step, peak memory,
#       open-close iterations per step (from the results file), detection time of its scene;
#   (2) detection_bench: LB-OBT detection per step for OBTs of 10^3 ... 10^6 triangles;
#   (3) many_blocks_bench: 36 ... 3000 blocks, time per step, steps/s, memory, split.
# Usage:
#   bench/run_bench.sh                        # builds build/ (Release) first, full 132,000 steps
#   BUILD=build-bench STEPS=5000 bench/run_bench.sh
#   NO_BUILD=1 ...     use the binaries in $BUILD/bin as they are
#   MB_STEPS=200       steps per many_blocks_bench case (default 200)
#   MB_COUNTS="36 300 1000 3000"   block counts of many_blocks_bench
#   DET_ARGS="--min-seconds 1"     extra arguments of detection_bench
#   ONLY="1 2 3"       run only some parts
# Timings are inflated when the machine is loaded: the load average is printed with each part.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$ROOT/$BUILD ;; esac
BIN=$BUILD/bin
STEPS=${STEPS:-132000}
MB_STEPS=${MB_STEPS:-200}
MB_COUNTS=${MB_COUNTS:-36 300 1000 3000}
DET_ARGS=${DET_ARGS:-}
ONLY=${ONLY:-1 2 3}
PY=${PYTHON:-python3}
SITE=samples/paper-complex
WORK=$BUILD/bench-run/paper-complex

want() { case " $ONLY " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
load() { cut -d' ' -f1-3 /proc/loadavg; }

echo "run_bench: $(date -u +%Y-%m-%dT%H:%M:%SZ), $(nproc) CPUs, build $BUILD, load average $(load)"
if [ -z "${NO_BUILD:-}" ]; then
  [ -f "$BUILD/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j"${JOBS:-2}" --target asc2obj obj2blk cutblocks dda-run detection_bench \
    many_blocks_bench >/dev/null
fi
for t in asc2obj obj2blk cutblocks dda-run detection_bench many_blocks_bench; do
  [ -x "$BIN/$t" ] || { echo "run_bench: $BIN/$t missing (build it, or set BUILD=)" >&2; exit 2; }
done
[ -x /usr/bin/time ] || { echo "run_bench: GNU time missing (apt-get install -y time)" >&2; exit 2; }

if want 1; then
  echo
  echo "== (1) paper-complex sample: $STEPS steps of dt 2e-4 s (Table 2; full run 132000 steps = 26.4 s) =="
  mkdir -p "$WORK"
  t0=$(date +%s.%N)
  make -s -f Makefile.pipeline SITE=$SITE OUT="$WORK" BIN="$BIN" "$WORK/site.blk" >"$WORK/pipeline.log" 2>&1 ||
    { cat "$WORK/pipeline.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  printf 'pipeline to site.blk (asc2obj, obj2blk, cutblocks; up to date = 0): %.2f s wall\n' "$(echo "$t1 - $t0" | bc -l)"
  sed "s/^steps[[:space:]].*/steps $STEPS/" $SITE/run.ctl >"$WORK/run.ctl"
  echo "dda-run start, load average $(load)"
  /usr/bin/time -v -o "$WORK/dda-run.time" "$BIN/dda-run" "$WORK/site.blk" "$WORK/run.ctl" -o "$WORK/results.ddr" -q \
    >"$WORK/dda-run.log" 2>&1 || { cat "$WORK/dda-run.log" >&2; exit 1; }
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/dda-run.time")
  "$PY" - "$WORK/results.ddr" "$rss" <<'PYEOF'
import json, sys
path, rss = sys.argv[1], int(sys.argv[2])
steps, oc, cuts, forced, end, header = [], [], 0, 0, None, None
for line in open(path):
    j = json.loads(line)
    t = j["type"]
    if t == "header": header = j
    elif t == "step":
        steps.append(j); oc.append(j["open_close"]); cuts += j.get("cuts", 0); forced += 1 if j.get("forced") else 0
    elif t == "end": end = j
n = len(steps)
wall = end["wall_seconds"] if end else float("nan")
print(f"blocks {len(header['blocks'])}, terrain {header['terrain']['ncols']} x {header['terrain']['nrows']} cells "
      f"({header['terrain']['triangles']} triangles), ctl {header['settings']['contact_tolerance']:.4g} m")
print(f"dda-run: status {end['status'] if end else 'no end line'}, {n} steps, simulated {steps[-1]['time']:.4g} s")
print(f"dda-run: total wall {wall:.2f} s, {1e3 * wall / max(n, 1):.3f} ms/step, {n / wall:.1f} steps/s, "
      f"peak memory {rss / 1024:.0f} MiB")
if oc:
    s = sorted(oc)
    print(f"open-close iterations per step: mean {sum(oc) / n:.2f}, median {s[n // 2]}, max {s[-1]}; "
          f"dt cuts {cuts}, forced steps {forced}")
    last = steps[-1]["contacts"]
    print(f"contacts after the last step: open {last[0]}, locked {last[1]}, sliding {last[2]}")
    if n >= 10:
        k = n // 10
        print(f"open-close mean in the first / last tenth: {sum(oc[:k]) / k:.2f} / {sum(oc[-k:]) / k:.2f}")
if end and "stage_seconds" in end:
    st = end["stage_seconds"]
    tot = sum(st.values())
    print("breakdown (wall s, ms/step, share of the stage total):")
    for name in ("detect", "match", "assemble", "solve", "states", "update"):
        v = st.get(name, 0.0)
        print(f"  {name:9s} {v:8.2f} s  {1e3 * v / max(n, 1):7.3f} ms/step  {100 * v / tot if tot else 0:5.1f} %")
    print(f"  (tries at a step {end['attempts']}, open-close iterations {end['open_close_iterations']}, "
          f"{end['open_close_iterations'] / max(end['attempts'], 1):.2f} per try; assemble/solve/states are per iteration)")
PYEOF
  echo "detection of this scene (start geometry, run ctl):"
  "$BIN/detection_bench" --blk "$WORK/site.blk" --ctl-from "$WORK/run.ctl" | sed 's/^/  /'
  echo "load average after (1): $(load)"
fi

if want 2; then
  echo
  echo "== (2) detection_bench: LB-OBT detection per step vs OBT size =="
  # shellcheck disable=SC2086
  "$BIN/detection_bench" $DET_ARGS
fi

if want 3; then
  echo
  echo "== (3) many_blocks_bench: many-block landslides, $MB_STEPS steps each =="
  # shellcheck disable=SC2086
  "$BIN/many_blocks_bench" --steps "$MB_STEPS" $MB_COUNTS
fi
echo
echo "run_bench: done, load average $(load)"
