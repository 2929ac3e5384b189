#!/usr/bin/env bash
# Fuzzing campaign over every reader (issue 11): builds the libFuzzer harnesses of fuzz/ with clang
# (-fsanitize=fuzzer,address,undefined) in build-fuzz/, makes seed corpora from samples/ (and, if a
# Release build exists in build/, the terrain OBJ, sidecar, BLK and results it derives from
# paper-simple), and runs each harness in turn.
#   bash scripts/fuzz.sh                      # 10 minutes per harness
#   bash scripts/fuzz.sh --seconds 60 blk obj # 1 minute each, two harnesses
# Needs clang and libclang-rt (bash scripts/install-deps.sh --with-fuzz). Crashes are written to
# build-fuzz/crashes/<target>/; copy each to tests/data/fuzz-regressions/<target>/ once it is
# fixed: CTest replays those through the normal reader entry points (tests/fuzz/).
# Prints per harness: execs, coverage (cov/ft of libFuzzer's last line), corpus size, new crashes;
# exits 1 if there were any.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=600
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
all=(blk run_control sidecar obj obj_scene results results_post asc checkpoint)
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (bash scripts/install-deps.sh --with-fuzz)" >&2; exit 1; }

B=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Debug -DDDA_FUZZ=ON -DDDA_BUILD_TESTS=OFF \
  -DDDA_BUILD_BENCH=OFF >/dev/null
cmake --build "$B" -j"$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

# Seeds.
S="$B/seeds"
rm -rf "$S"
for t in "${all[@]}"; do mkdir -p "$S/$t"; done

for f in samples/*/dem.asc samples/*/slip.asc; do [ -f "$f" ] && cp "$f" "$S/asc/$(echo "$f" | tr / _)" || true; done
for f in samples/*/run.ctl; do cp "$f" "$S/run_control/$(echo "$f" | tr / _)"; done
cp samples/paper-simple/blocks.obj "$S/obj/"
cp samples/paper-simple/blocks.obj "$S/obj_scene/"
if [ -x build/bin/asc2obj ] && [ -x build/bin/obj2blk ] && [ -x build/bin/dda-run ]; then
  W="$B/seed-work"
  mkdir -p "$W"
  build/bin/asc2obj -q samples/paper-simple/dem.asc "$W/terrain.obj"
  build/bin/obj2blk "$W/terrain.obj" --blocks samples/paper-simple/blocks.obj -o "$W/site.blk"
  printf 'time_step 5e-4\nsteps 20\noutput_interval 10\noff_terrain continue\n' > "$W/short.ctl"
  build/bin/dda-run -q "$W/site.blk" "$W/short.ctl" -o "$W/results.ddr"
  # a checkpoint: a long run interrupted after a second keeps the one written at the interruption
  printf 'time_step 5e-4\nsteps 100000000\ncheckpoint_interval 10\noff_terrain continue\n' > "$W/ckpt.ctl"
  timeout -s INT 1 build/bin/dda-run -q "$W/site.blk" "$W/ckpt.ctl" -o "$W/ckpt.ddr" 2>/dev/null || true
  [ -f "$W/ckpt.ddr.ckpt" ] && cp "$W/ckpt.ddr.ckpt" "$S/checkpoint/" || true
  cp "$W/terrain.obj" "$S/obj/"; cp "$W/terrain.obj" "$S/obj_scene/"
  cp "$W/terrain.obj.grid.json" "$S/sidecar/"
  cp "$W/site.blk" "$S/blk/"
  cp "$W/results.ddr" "$S/results/"; cp "$W/results.ddr" "$S/results_post/"
else
  echo "fuzz.sh: no Release build in build/: seeds from samples/ only (BLK, sidecar, results harnesses start empty)" >&2
fi
for t in "${all[@]}"; do
  [ -d "tests/data/fuzz-regressions/$t" ] && cp tests/data/fuzz-regressions/$t/* "$S/$t/" 2>/dev/null || true
done

printf '%-13s %12s %8s %8s %8s %s\n' target execs cov ft corpus new-crashes
found=0
for t in "${targets[@]}"; do
  C="$B/corpus/$t"; X="$B/crashes/$t"; L="$B/logs/$t.log"
  mkdir -p "$C" "$X" "$B/logs"
  before=$(ls "$X" | wc -l)
  ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$B/fuzz/fuzz_$t" "$C" "$S/$t" -max_total_time="$seconds" -max_len=65536 -timeout=20 -rss_limit_mb=2560 \
    -artifact_prefix="$X/" -print_final_stats=1 >"$L" 2>&1 || true
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$L" | grep -o '[0-9]*$' || echo "?")
  last=$(grep -E '^#[0-9]+[[:space:]].*cov:' "$L" | tail -1 || true)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || echo "?")
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || echo "?")
  new=$(( $(ls "$X" | wc -l) - before ))
  [ "$new" -eq 0 ] || found=1
  printf '%-13s %12s %8s %8s %8s %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$(ls "$C" | wc -l)" "$new"
done
# Exit 1 if this campaign found a crash (kept in $B/crashes/<target>/, log in $B/logs/).
exit "$found"
