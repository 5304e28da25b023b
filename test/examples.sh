#!/bin/sh
# SPDX-License-Identifier: MIT
# examples.sh -- builds and runs every code example of shwave.h and README.md
# (make examples; make test runs it), and checks what they print against the
# command line and the golden files.
#
#   test/examples.sh                 against the tree: ./shwave (or $SHWAVE),
#                                    ./shwave.h and ./libshwave.so.0 (make shared)
#   test/examples.sh --prefix DIR    against an installed copy only: DIR/bin,
#                                    DIR/include, DIR/lib (install_test.sh)
#
# The examples are taken from the files themselves: the header's between the
# lines "** example begin" and "** example end", the README's from the fenced
# block after each "<!-- example: NAME -->" marker (link.sh: the compile
# lines, prog.c, prog.cpp, shwave_demo.py).  Every example is built and run
# in a temporary directory that holds nothing of the tree but the sources
# copied there.  Checks, one line each on stdout ("ok - example: ...",
# "skip - example: ..." with the reason, or "FAIL - example: ..."):
#   1. the exported symbols of the shared library are exactly shw_ ones, and
#      every function of shwave.h is among them (skip without nm);
#   2. the header's example (C99, -pedantic -Wall -Wextra -Werror) prints the
#      roots of `shwave roots --k 1`;
#   3. prog.c, built by the README's compile line, prints the R and T of
#      `shwave graded --case 1` at 60, 80, 100 kHz;
#   4. prog.cpp, built by the README's second compile line, prints exactly
#      `shwave roots --k 0.5 --N 10` (skip without c++);
#   5. shwave_demo.py (python3, ctypes and csv only): its Structure classes have
#      the offsets and sizes of the header's structs (as the C compiler lays them
#      out), it finds the golden roots and prints the R and T of
#      `shwave graded` at 80 kHz (skip without python3).
# Exit status 1 if any check failed, else 0.
set -u
cd "$(dirname "$0")/.." || exit 2
top=$(pwd)
prefix=""
[ "${1:-}" = "--prefix" ] && prefix=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave-examples.XXXXXX") || { echo "FAIL - example: mktemp failed"; exit 1; }
trap 'rm -rf "$tmp"' EXIT
failed=0
ok() { echo "ok - example: $1"; }
skip() { echo "skip - example: $1"; }
bad() {
  echo "FAIL - example: $1"
  failed=1
  if [ $# -ge 2 ] && [ -s "$2" ]; then sed -n '1,20s/^/    /p' "$2" >&2; fi
}

# where the header, the library and the program are
if [ -n "$prefix" ]; then
  inc=$prefix/include; libdir=$prefix/lib; exe=$prefix/bin/shwave; what="installed in $prefix"
else
  inc=$top; libdir=$top; exe=${SHWAVE:-$top/shwave}; what="the tree"
fi
major=$(sed -n 's/^#define SHW_VERSION_MAJOR \([0-9]*\).*/\1/p' "$inc/shwave.h")
so=$libdir/libshwave.so.$major
[ -f "$so" ] || { bad "no $so (make shared)"; exit 1; }
[ -x "$exe" ] || { bad "no $exe"; exit 1; }
LD_LIBRARY_PATH=$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export LD_LIBRARY_PATH
cc=${CC:-cc}
cxx=${CXX:-c++}

# pkg-config: the installed shwave.pc, or one made for the tree
if [ -n "$prefix" ]; then
  PKG_CONFIG_PATH=$prefix/lib/pkgconfig
else
  mkdir -p "$tmp/pc"
  sed -e "s|@PREFIX@|$top|g" -e "s|@LIBDIR@|$top|g" -e "s|@INCLUDEDIR@|$top|g" \
      -e "s|@VERSION@|$(sed -n 's/^#define SHW_VERSION "\(.*\)"/\1/p' shwave.h)|g" shwave.pc.in > "$tmp/pc/shwave.pc"
  PKG_CONFIG_PATH=$tmp/pc
fi
export PKG_CONFIG_PATH

# extract NAME OUT: the README's fenced block after <!-- example: NAME -->
extract() {
  awk -v name="$1" '
    $0 == "<!-- example: " name " -->" { want = 1; next }
    want == 1 && /^```/ { want = 2; next }
    want == 2 && /^```/ { exit }
    want == 2 { print }' README.md > "$2"
  [ -s "$2" ]
}

# 1. exports
if command -v nm > /dev/null 2>&1; then
  nm -D --defined-only "$so" 2> /dev/null | awk 'NF >= 3 {print $3}' | sort > "$tmp/exports"
  other=$(grep -cv '^shw_' "$tmp/exports")
  sed -n 's/^[a-z][a-z_ ]*[ *]\(shw_[a-z0-9_]*\)(.*/\1/p' "$inc/shwave.h" | sort -u > "$tmp/declared"
  missing=$(comm -23 "$tmp/declared" "$tmp/exports" | tr '\n' ' ')
  nexp=$(wc -l < "$tmp/exports" | tr -d ' ')
  soname=$(readelf -d "$so" 2> /dev/null | sed -n 's/.*SONAME.*\[\(.*\)\].*/\1/p')
  if [ "$other" -ne 0 ] || [ -n "$missing" ] || [ "$nexp" -lt 10 ]; then
    grep -v '^shw_' "$tmp/exports" > "$tmp/other"
    bad "libshwave.so exports $other non-shw_ symbol(s), lacks: ${missing:-none}" "$tmp/other"
  elif [ -n "$soname" ] && [ "$soname" != "libshwave.so.$major" ]; then
    bad "the soname is $soname, not libshwave.so.$major"
  else
    ok "libshwave.so ($what) exports exactly the $nexp shw_ functions of shwave.h, soname ${soname:-(no readelf)}"
  fi
else
  skip "exports not checked: no nm"
fi

# 2. the header's example
sed -n '/^\*\* example begin$/,/^\*\* example end$/p' "$inc/shwave.h" | sed -e '1d' -e '$d' -e 's/^\*\*     //' > "$tmp/header_example.c"
if [ ! -s "$tmp/header_example.c" ]; then
  bad "no example between '** example begin' and '** example end' in shwave.h"
elif ! (cd "$tmp" && $cc -std=c99 -pedantic -Wall -Wextra -Werror -I"$inc" -o header_example header_example.c -L"$libdir" -lshwave -lm) > "$tmp/cc.log" 2>&1; then
  bad "the header's example does not compile ($cc -std=c99 -pedantic -Wall -Wextra -Werror)" "$tmp/cc.log"
else
  "$tmp/header_example" > "$tmp/header_example.out" 2>&1
  "$exe" roots --k 1 | awk -F, 'NR > 1 {print $2 " " $3}' > "$tmp/header_example.ref"
  if cmp -s "$tmp/header_example.out" "$tmp/header_example.ref"; then
    ok "the header's example compiles warning-free (C99) and prints the $(wc -l < "$tmp/header_example.ref" | tr -d ' ') roots of shwave roots --k 1"
  else
    bad "the header's example prints other roots than shwave roots --k 1" "$tmp/header_example.out"
  fi
fi

# 3 and 4. the README's compile lines, C and C++
if ! extract link.sh "$tmp/link.sh" || ! extract prog.c "$tmp/prog.c" || ! extract prog.cpp "$tmp/prog.cpp"; then
  bad "README.md lacks one of the examples link.sh, prog.c, prog.cpp"
elif ! command -v pkg-config > /dev/null 2>&1; then
  skip "README's compile lines not run: no pkg-config"
else
  cline=$(grep '^cc ' "$tmp/link.sh")
  xline=$(grep '^c++ ' "$tmp/link.sh")
  if ! (cd "$tmp" && $cc -std=c99 -pedantic -Wall -Wextra -Werror -fsyntax-only -I"$inc" prog.c) > "$tmp/cc.log" 2>&1; then
    bad "README prog.c is not warning-free C99" "$tmp/cc.log"
  elif ! (cd "$tmp" && eval "$cline") > "$tmp/cc.log" 2>&1; then
    bad "README's line '$cline' fails" "$tmp/cc.log"
  else
    "$tmp/prog" > "$tmp/prog.out" 2>&1
    "$exe" graded --case 1 --fmin 60e3 --fmax 100e3 --df 20e3 --quiet |
      awk -F, 'NR > 1 {printf "%g Hz: R = %.6f, T = %.6f\n", $1, $(NF - 1), $NF}' > "$tmp/prog.ref"
    # the same numbers to 1e-9 (absolute: R and T are fractions of 1); the
    # sanitizer builds round differently in the last digits
    if [ "$(wc -l < "$tmp/prog.out")" = "$(wc -l < "$tmp/prog.ref")" ] && [ -s "$tmp/prog.ref" ] &&
       paste -d' ' "$tmp/prog.out" "$tmp/prog.ref" | awk '{ sub(/,/, "", $5); sub(/,/, "", $13);
         if ($1 != $9 || ($5 - $13) ^ 2 > 1e-18 || ($8 - $16) ^ 2 > 1e-18) bad = 1 } END { exit bad }'; then
      ok "README prog.c, built by '$cline', prints the R and T of shwave graded --case 1 at 60-100 kHz"
    else
      bad "README prog.c prints other R, T than shwave graded --case 1" "$tmp/prog.out"
    fi
  fi
  if ! command -v c++ > /dev/null 2>&1; then
    skip "README prog.cpp not built: no c++ compiler"
  elif ! (cd "$tmp" && c++ -std=c++11 -pedantic -Wall -Wextra -Werror -fsyntax-only -I"$inc" prog.cpp) > "$tmp/cxx.log" 2>&1; then
    bad "README prog.cpp is not warning-free C++11" "$tmp/cxx.log"
  elif ! (cd "$tmp" && eval "$xline") > "$tmp/cxx.log" 2>&1; then
    bad "README's line '$xline' fails" "$tmp/cxx.log"
  else
    "$tmp/prog_cpp" > "$tmp/prog_cpp.out" 2>&1
    "$exe" roots --k 0.5 --N 10 > "$tmp/prog_cpp.ref"
    if cmp -s "$tmp/prog_cpp.out" "$tmp/prog_cpp.ref"; then
      ok "README prog.cpp, built by '$xline' ($(c++ --version | head -n 1)), prints exactly shwave roots --k 0.5 --N 10"
    else
      bad "README prog.cpp prints otherwise than shwave roots --k 0.5 --N 10" "$tmp/prog_cpp.out"
    fi
  fi
fi

# 5. Python
if ! extract shwave_demo.py "$tmp/shwave_demo.py"; then
  bad "README.md lacks the example shwave_demo.py"
elif ! command -v python3 > /dev/null 2>&1; then
  skip "README shwave_demo.py not run: no python3"
else
  # its ctypes Structures against the header: "struct field offset" lines and
  # "struct sizeof size", once from ctypes and once from a C program that the
  # same script writes (a field the header lacks does not compile)
  cat > "$tmp/layout.py" << 'PYEOF'
import ctypes, re, sys
src = open(sys.argv[1]).read()
names = dict(re.findall(r"^class (\w+)\(ctypes\.Structure\):\s*# (shw_\w+)", src, re.M))
code = src.split("\nlib.")[0].split("lib = ctypes.CDLL(sys.argv[1])", 1)[1]
env = {"ctypes": ctypes}
exec(code, env)
out, c = [], ['#include <stddef.h>', '#include <stdio.h>', '#include "shwave.h"', 'int main(void)', '{']
for py, cn in sorted(names.items()):
    cls = env[py]
    for f in cls._fields_:
        out.append("%s %s %d" % (cn, f[0], getattr(cls, f[0]).offset))
        c.append('  printf("%s %s %%d\\n", (int)offsetof(%s, %s));' % (cn, f[0], cn, f[0]))
    out.append("%s sizeof %d" % (cn, ctypes.sizeof(cls)))
    c.append('  printf("%s sizeof %%d\\n", (int)sizeof(%s));' % (cn, cn))
c += ['  return 0;', '}']
open(sys.argv[2], "w").write("\n".join(c) + "\n")
print("\n".join(out))
PYEOF
  if ! python3 "$tmp/layout.py" "$tmp/shwave_demo.py" "$tmp/layout.c" > "$tmp/layout.py.out" 2>&1 ||
     ! (cd "$tmp" && $cc -std=c99 -I"$inc" -o layout layout.c) > "$tmp/layout.log" 2>&1 ||
     ! "$tmp/layout" > "$tmp/layout.c.out" || ! cmp -s "$tmp/layout.py.out" "$tmp/layout.c.out"; then
    { diff "$tmp/layout.py.out" "$tmp/layout.c.out"; cat "$tmp/layout.log"; } > "$tmp/layout.err" 2>&1
    bad "README shwave_demo.py: its ctypes Structures do not match shwave.h's structs" "$tmp/layout.err"
  else
    ok "README shwave_demo.py: its $(grep -c sizeof "$tmp/layout.c.out") ctypes Structures match shwave.h field by field ($(grep -vc sizeof "$tmp/layout.c.out") offsets and the sizes)"
  fi
  cp data/fig2a_bands.csv "$tmp/fig2a_bands.csv"
  if ! (cd "$tmp" && python3 shwave_demo.py "$so" fig2a_bands.csv) > "$tmp/py.out" 2>&1; then
    bad "README shwave_demo.py fails" "$tmp/py.out"
  else
    ref=$("$exe" graded --case 1 --fmin 80e3 --fmax 80e3 --quiet | awk -F, 'NR == 2 {printf "Case 1 at 80 kHz: R = %s, T = %s\n", $(NF - 1), $NF}')
    if printf '%s\n%s\n' "$(sed -n 2p "$tmp/py.out")" "$ref" | awk -F'[=,]' '
         NR == 1 { r = $2; t = $4; head = $1 } NR == 2 { if ($1 != head || (r - $2) ^ 2 > 1e-18 || (t - $4) ^ 2 > 1e-18) bad = 1 }
         END { exit (NR != 2 || bad) }'; then
      ok "README shwave_demo.py (python3 $(python3 -c 'import platform; print(platform.python_version())'), ctypes + csv): $(sed -n 1p "$tmp/py.out" | sed 's/^shwave [^:]*: //'), and shwave graded's R, T at 80 kHz"
    else
      bad "README shwave_demo.py prints '$(sed -n 2p "$tmp/py.out")', shwave graded '$ref'" "$tmp/py.out"
    fi
  fi
fi
exit $failed
