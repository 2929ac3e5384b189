#!/usr/bin/env bash
# Fresh machine to results: installs what is missing, builds, runs every sample pipeline end to end.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
make -f Makefile.pipeline all-samples
