#!/usr/bin/env bash
# Installs the Debian packages landslide-dda needs, only those that are missing.
# Uses sudo when not root. Safe to run again.
#   bash scripts/install-deps.sh               # build, test and plot dependencies
#   bash scripts/install-deps.sh --with-tools  # also the tools users open our outputs with
#                                              # (Blender, ParaView with pvpython, QGIS), for the
#                                              # tests labelled "slow" that drive them
#   bash scripts/install-deps.sh --with-fuzz   # also clang + libFuzzer for scripts/fuzz.sh
#   bash scripts/install-deps.sh --with-slurm  # also Slurm and MUNGE, for the sweep tests' local
#                                              # cluster (scripts/slurm-local.sh); in --with-tools too
set -euo pipefail
PKGS=(build-essential cmake git make pkg-config
      libgdal-dev gdal-bin python3-gdal libeigen3-dev libassimp-dev assimp-utils
      libsuitesparse-dev catch2 libcli11-dev nlohmann-json3-dev python3-numpy python3-matplotlib python3-pil
      zlib1g-dev time bc libgomp1
      help2man dpkg-dev binutils)  # man pages from --help; cpack -G DEB (dpkg-shlibdeps); readelf
# python3-paraview (pvpython, with VTK's Python modules) conflicts with python3-vtk9 in Debian 12:
# the slow VTK tests run VTK's readers under pvpython, so python3-vtk9 is not needed.
TOOL_PKGS=(blender paraview python3-paraview python3-qgis xvfb xauth)
SLURM_PKGS=(slurm-wlm munge)  # slurmctld, slurmd, sbatch...; munged (docs/sweep.md)
FUZZ_PKGS=(clang libclang-rt-dev)  # libclang-rt-dev: libFuzzer and the sanitizer runtimes of clang
for a in "$@"; do
  case "$a" in
    --with-tools) PKGS+=("${TOOL_PKGS[@]}" "${SLURM_PKGS[@]}") ;;
    --with-slurm) PKGS+=("${SLURM_PKGS[@]}") ;;
    --with-fuzz) PKGS+=("${FUZZ_PKGS[@]}") ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "install-deps: unknown option '$a' (see --help)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then echo "install-deps: all packages present"; exit 0; fi
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
