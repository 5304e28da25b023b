#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# install_test.sh -- checks `make install` (make install-test).
#
#  1. make install PREFIX=$tmp: the five files are there (bin/shwave,
#     include/shwave.h, lib/libshwave.a, share/man/man1/shwave.1,
#     lib/pkgconfig/shwave.pc), and the installed shwave runs;
#  2. test/example.c, compiled against $tmp only (pkg-config with
#     PKG_CONFIG_PATH if pkg-config exists, else -I/-L), with
#     -std=c99 -pedantic -Wall -Wextra -Werror, runs and finds the first root;
#  3. the man page renders without warnings (groff -man -Tutf8 -ww, else
#     man --warnings -l, else not rendered), carries the header's version and
#     documents every command and flag that the installed `shwave --help` lists;
#  4. DESTDIR staging puts the files under DESTDIR$PREFIX with the plain
#     PREFIX in shwave.pc, and make uninstall removes them.
#  5. (issue 12) the shared library is installed too (lib/libshwave.so.X.Y.Z
#     and the links libshwave.so.X, libshwave.so); example.c linked by
#     pkg-config uses it (NEEDED libshwave.so.X), and links statically
#     against lib/libshwave.a as well; test/examples.sh --prefix builds and
#     runs the header's example and the README's C, C++ and Python programs
#     against the installed files only.
#
# Prints exactly one line on stdout, "ok - install: ..." or
# "FAIL - install: ...", with details of a failure on stderr; exit 0 or 1.
# Run from anywhere; uses $MAKE (make) and $CC (cc).
set -u
cd "$(dirname "$0")/.." || exit 2
make=${MAKE:-make}
cc=${CC:-cc}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave-install.XXXXXX") || { echo "FAIL - install: mktemp failed"; exit 1; }
trap 'rm -rf "$tmp"' EXIT
p=$tmp/prefix

fail() {
  echo "FAIL - install: $1"
  if [ $# -ge 2 ] && [ -s "$2" ]; then sed -n '1,30s/^/    /p' "$2" >&2; fi
  exit 1
}

# 1. install
"$make" -s install PREFIX="$p" > "$tmp/make.log" 2>&1 || fail "make install PREFIX=$p failed" "$tmp/make.log"
version=$(sed -n 's/^#define SHW_VERSION "\(.*\)"/\1/p' shwave.h)
major=${version%%.*}
files="bin/shwave include/shwave.h lib/libshwave.a share/man/man1/shwave.1 lib/pkgconfig/shwave.pc lib/libshwave.so.$version lib/libshwave.so.$major lib/libshwave.so"
nfiles=$(echo $files | wc -w)
for f in $files; do
  [ -f "$p/$f" ] || fail "make install did not install $f"
done
[ -x "$p/bin/shwave" ] || fail "bin/shwave is not executable"
[ -L "$p/lib/libshwave.so.$major" ] && [ -L "$p/lib/libshwave.so" ] || fail "lib/libshwave.so.$major and lib/libshwave.so are not links"
version=$(sed -n 's/^#define SHW_VERSION "\(.*\)"/\1/p' "$p/include/shwave.h")
got=$("$p/bin/shwave" --version 2>&1) || fail "installed shwave --version failed: $got"
[ "$got" = "shwave $version" ] || fail "installed shwave --version says '$got', the header $version"

# 2. the example, against the installed files only (copied out of the tree,
# so that nothing of the source tree can be found by the compiler)
cp test/example.c "$tmp/example.c"
if command -v pkg-config > /dev/null 2>&1; then
  how=pkg-config
  export PKG_CONFIG_PATH="$p/lib/pkgconfig"
  flags=$(pkg-config --cflags --libs shwave 2> "$tmp/pc.log") || fail "pkg-config --cflags --libs shwave failed" "$tmp/pc.log"
  pcv=$(pkg-config --modversion shwave)
  [ "$pcv" = "$version" ] || fail "pkg-config --modversion shwave is '$pcv', the header $version"
else
  how="-I/-L (no pkg-config)"
  flags="-I$p/include -L$p/lib -lshwave -lm"
fi
# shellcheck disable=SC2086
(cd "$tmp" && $cc -std=c99 -pedantic -Wall -Wextra -Werror -o example example.c $flags) > "$tmp/cc.log" 2>&1 ||
  fail "cannot build test/example.c against the installed library ($cc ... $flags)" "$tmp/cc.log"
LD_LIBRARY_PATH="$p/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$tmp/example" > "$tmp/example.out" 2>&1 || fail "test/example.c failed" "$tmp/example.out"
root1=$(sed -n 's/^first root \([0-9.e+]*\) Hz.*/\1/p' "$tmp/example.out")

# 5. the shared library: used by the pkg-config link, the static one on request,
# and the examples of the header and the README against the installed files only
if command -v readelf > /dev/null 2>&1; then
  readelf -d "$tmp/example" | grep -q "NEEDED.*\[libshwave.so.$major\]" || fail "example linked by $how does not use libshwave.so.$major"
fi
(cd "$tmp" && $cc -std=c99 -pedantic -Wall -Wextra -Werror -I"$p/include" -o example_static example.c "$p/lib/libshwave.a" -lm) > "$tmp/cc2.log" 2>&1 ||
  fail "cannot link test/example.c statically against lib/libshwave.a" "$tmp/cc2.log"
"$tmp/example_static" > "$tmp/example_static.out" 2>&1 && cmp -s "$tmp/example.out" "$tmp/example_static.out" ||
  fail "example.c linked statically prints otherwise than linked with the shared library" "$tmp/example_static.out"
./test/examples.sh --prefix "$p" > "$tmp/examples.out" 2> "$tmp/examples.err" || fail "test/examples.sh --prefix (the header's and README's examples against the installed files)" "$tmp/examples.out"
nex=$(grep -c '^ok - ' "$tmp/examples.out")
nskip=$(grep -c '^skip - ' "$tmp/examples.out")

# 3. the man page
man1=$p/share/man/man1/shwave.1
if command -v groff > /dev/null 2>&1; then
  render=groff
  groff -man -Tutf8 -ww -z "$man1" > "$tmp/man.log" 2>&1 || fail "groff -man failed on shwave.1" "$tmp/man.log"
elif command -v man > /dev/null 2>&1; then
  render="man -l"
  man --warnings -l "$man1" > /dev/null 2> "$tmp/man.log" || fail "man -l failed on shwave.1" "$tmp/man.log"
else
  render="not rendered (no groff, no man)"
  : > "$tmp/man.log"
fi
[ -s "$tmp/man.log" ] && fail "the man page renders with warnings ($render)" "$tmp/man.log"
grep -q "^\.TH SHWAVE 1 .*\"shwave $version\"" "$man1" || fail "the .TH line of shwave.1 does not say \"shwave $version\" (the header's version)"
missing=""
for flag in $("$p/bin/shwave" --help=markdown | sed -n 's/^| `--\([A-Za-z0-9-]*\)` |.*/\1/p'); do
  grep -qF -- "\\-\\-${flag//-/\\-}" "$man1" || missing="$missing --$flag"
done
for cmd in $("$p/bin/shwave" --help | sed -n '/^commands:/,/^$/s/^  \([a-z][a-z-]*\) .*/\1/p'); do
  grep -q "^\.B ${cmd}\$" "$man1" || missing="$missing $cmd"
done
[ -z "$missing" ] || fail "shwave.1 does not document:$missing (see shwave --help)"

# 4. DESTDIR staging and uninstall
"$make" -s install DESTDIR="$tmp/stage" PREFIX=/opt/shwave > "$tmp/make2.log" 2>&1 ||
  fail "make install DESTDIR=... PREFIX=/opt/shwave failed" "$tmp/make2.log"
for f in $files; do
  [ -f "$tmp/stage/opt/shwave/$f" ] || fail "DESTDIR staging did not install DESTDIR/opt/shwave/$f"
done
grep -qx 'prefix=/opt/shwave' "$tmp/stage/opt/shwave/lib/pkgconfig/shwave.pc" ||
  fail "shwave.pc under DESTDIR does not say prefix=/opt/shwave" "$tmp/stage/opt/shwave/lib/pkgconfig/shwave.pc"
"$make" -s uninstall PREFIX="$p" > "$tmp/make3.log" 2>&1 || fail "make uninstall failed" "$tmp/make3.log"
left=$(find "$p" -type f -o -type l | wc -l)
[ "$left" -eq 0 ] || fail "make uninstall left $left file(s) in $p"

echo "ok - install: make install PREFIX=tmp ($nfiles files, shwave $version), example.c built with $how (shared) and statically, run (first root ${root1:-?} Hz), $nex examples of shwave.h and README against the installed files ($nskip skipped), shwave.1 clean ($render) and covers every command and flag of --help, DESTDIR staging, uninstall"
exit 0
