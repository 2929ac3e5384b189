#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs the fast tests, the sample pipeline,
# and the same tests under AddressSanitizer + UndefinedBehaviorSanitizer.
# Slow validations (CTest label "slow") run with: ctest --test-dir build -L slow
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
ctest --test-dir build -LE slow --output-on-failure -j"$(nproc)"
echo "== solver-only build (-DDDA_SOLVER_ONLY=ON: dda-run from a BLK, no GDAL, assimp or plots) =="
# Only libdda's solver part, dda-run and the tests that need nothing else (docs/install.md).
cmake -S . -B build-solver -DCMAKE_BUILD_TYPE=Release -DDDA_SOLVER_ONLY=ON >/dev/null
cmake --build build-solver -j"$(nproc)"
if ldd build-solver/bin/dda-run | grep -E "libgdal|libassimp"; then
  echo "solver-only dda-run links GDAL or assimp" >&2
  exit 1
fi
ctest --test-dir build-solver -LE slow --output-on-failure -j"$(nproc)"
echo "== sanitizer build (ASan + UBSan) =="
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DDDA_SANITIZE=ON -DDDA_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
# The real-DEM fast-vs-plain comparison (5 min under ASan) runs in the Release pass; its random-DEM
# twin covers the same code here. So do paper-complex's determinism hashes (2,000 steps at 1, 2 and
# 4 threads, minutes under ASan): paper-simple's run the same stages here. The allocation counter
# (tests/sim/test_no_alloc.cpp interposes malloc) does not see ASan's allocator: Release pass only.
ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-asan -LE "slow|nosan" -E "real DEM: OBT window|determinism: paper-complex|no allocation" \
  --output-on-failure -j"$(nproc)"
# Optional: a short run of every fuzz harness (docs/fuzzing.md), e.g. DDA_FUZZ_SECONDS=20.
if [ -n "${DDA_FUZZ_SECONDS:-}" ]; then
  echo "== fuzz harnesses, ${DDA_FUZZ_SECONDS} s each =="
  bash scripts/install-deps.sh --with-fuzz
  bash scripts/fuzz.sh --seconds "$DDA_FUZZ_SECONDS"  # exit 1 on a crash
fi
