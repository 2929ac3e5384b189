#!/usr/bin/env bash
# Checks what `cmake --install` and `cpack -G DEB` ship (docs/install.md), for CTest:
#   bash scripts/check_install.sh BUILD_DIR
# 1. cmake --install into a temporary prefix, then MOVED elsewhere: the tools must still run
#    (RUNPATH $ORIGIN/../lib, checked with readelf -d) and find libdda there; the headers, docs,
#    man pages and dda-post's plotting script are present.
# 2. cpack -G DEB, the package unpacked with dpkg-deb -x into a temporary root: the installed
#    asc2obj --help runs there, and turns a DEM into an OBJ.
# Needs readelf (binutils), dpkg-deb and dpkg-shlibdeps (dpkg-dev), help2man: fails without them.
set -euo pipefail
build=$(cd "${1:?usage: check_install.sh BUILD_DIR}" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dda_install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check_install: FAIL: $*" >&2; exit 1; }
for t in readelf dpkg-deb dpkg-shlibdeps help2man cpack; do
  command -v "$t" > /dev/null || fail "$t not found (bash scripts/install-deps.sh)"
done
tools="asc2obj obj2blk cutblocks obstacles dda-run dda-post"

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || fail "cmake --install: $(tail -1 "$tmp/install.log")"
mv "$tmp/prefix" "$tmp/moved"
p="$tmp/moved"
libdir=lib
[ -e "$p/lib/libdda.so" ] || libdir=$(cd "$p" && dirname "$(find . -name 'libdda.so' | head -1)" | sed 's|^\./||')
[ -e "$p/$libdir/libdda.so" ] || fail "no libdda.so installed"
for t in $tools; do
  [ -x "$p/bin/$t" ] || fail "bin/$t not installed"
  rp=$(readelf -d "$p/bin/$t" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
  [ "$rp" = "\$ORIGIN/../$libdir" ] || fail "bin/$t: RUNPATH is '$rp', expected \$ORIGIN/../$libdir"
  env -u LD_LIBRARY_PATH "$p/bin/$t" --help > /dev/null || fail "moved bin/$t --help does not run"
  [ -s "$p/share/man/man1/$t.1" ] || fail "no man page share/man/man1/$t.1"
  grep -q '^.SH OPTIONS' "$p/share/man/man1/$t.1" || fail "man page $t.1 lacks the options of --help"
done
loaded=$(ldd "$p/bin/asc2obj" | grep libdda)
case "$loaded" in *"=> $p/bin/../$libdir/libdda"*) ;; *) fail "moved asc2obj does not load the moved libdda: $loaded" ;; esac
[ -x "$p/bin/contours2dem.sh" ] || fail "bin/contours2dem.sh not installed"
[ -s "$p/include/dda/geom/polyhedron.h" ] || fail "headers not installed in include/dda/"
[ -s "$p/share/doc/landslide-dda/README.md" ] && [ -s "$p/share/doc/landslide-dda/asc2obj.md" ] || fail "docs not installed"
[ -s "$p/share/landslide-dda/dda_plots.py" ] || fail "dda_plots.py not installed"
[ -s "$p/share/landslide-dda/sweep_plots.py" ] || fail "sweep_plots.py not installed"

(cd "$tmp" && cpack -G DEB -B "$tmp/pkg" --config "$build/CPackConfig.cmake" > "$tmp/cpack.log" 2>&1) ||
  fail "cpack -G DEB: $(grep -i error "$tmp/cpack.log" | head -2)"
deb=$(ls "$tmp"/pkg/*.deb | head -1)
[ -n "$deb" ] || fail "cpack made no .deb"
dpkg-deb -x "$deb" "$tmp/root"
r="$tmp/root/usr"
help=$(env -u LD_LIBRARY_PATH "$r/bin/asc2obj" --help) && [[ "$help" == *"Usage: asc2obj"* ]] || fail "the package's asc2obj --help does not run"
env -u LD_LIBRARY_PATH "$r/bin/asc2obj" "$src/samples/paper-simple/dem.asc" -o "$tmp/t.obj" -q ||
  fail "the package's asc2obj does not convert a DEM"
[[ "$(dpkg-deb -f "$deb" Depends)" == *libgdal* ]] || fail "package Depends lack libgdal: $(dpkg-deb -f "$deb" Depends)"
echo "check_install: ok: $(basename "$deb"), $(dpkg-deb -c "$deb" | wc -l) entries; installed tree relocatable (RUNPATH \$ORIGIN/../$libdir)"
