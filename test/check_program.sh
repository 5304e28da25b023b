#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make check-program (issue 21): Book III of shwave.c, the program, uses only
# what shwave.h declares.  shwave.c with -DSHW_PROGRAM_ONLY is the command
# line without Books I-II, in a translation unit that cannot see the
# library's statics; it must compile warning-free (-Werror), link against
# the library's object (-DSHW_NO_MAIN), and write the same bytes as the
# one-unit ./shwave for commands that reach each public function it uses
# (roots; mode with its VTK field outside the material; a graded plate's
# stop locations; a stub file read back).  Builds into build/, about 15 s.
set -u
cd "$(dirname "$0")/.." || exit 2
CC=${CC:-cc}
CFLAGS=${CFLAGS:--std=c99 -pedantic -Wall -Wextra -O2}
mkdir -p build/program
[ -f build/.gitignore ] || echo '*' > build/.gitignore
d=build/program
fail=0
say() { echo "check-program: $*"; }
$CC $CFLAGS -Werror -DSHW_NO_MAIN -c -o $d/lib.o shwave.c || { say "FAILED: the library does not build"; exit 1; }
$CC $CFLAGS -Werror -DSHW_PROGRAM_ONLY -c -o $d/cli.o shwave.c || { say "FAILED: Book III does not build against shwave.h alone"; exit 1; }
$CC $CFLAGS -o $d/shwave-split $d/cli.o $d/lib.o -lm || { say "FAILED: Book III does not link against the library"; exit 1; }
$CC $CFLAGS -o $d/shwave-one shwave.c -lm || { say "FAILED: shwave.c does not build"; exit 1; }
printf 'x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.005,0.002,0.002,0.002,0.002\n0.015,0.003,0.002,0.001,0.004\n' > $d/stubs.csv
run() {  # run NAME ARGS...: both binaries, in their own directories; stdout and every file must agree
  local name=$1 b
  shift
  for b in split one; do
    rm -rf "$d/$b.$name" && mkdir -p "$d/$b.$name"
    (cd "$d/$b.$name" && "../shwave-$b" "$@" > stdout.txt 2> stderr.txt; echo $? > status.txt)
  done
  if diff -r "$d/split.$name" "$d/one.$name" > /dev/null; then echo "ok - $name"; else echo "FAIL - $name: the split build differs"; fail=1; fi
}
run roots roots --N 4
run mode mode --band 2 --res 21 --quiet --csv m.csv --vtk m.vtk
run stop graded --case 1 --fmin 100e3 --fmax 104e3 --df 2e3 --M0 8 --quiet --stop s.csv
run stubs graded --stubs ../stubs.csv --fmin 100e3 --fmax 102e3 --df 1e3 --M0 8 --quiet --out r.csv
run bad roots --N 1e9
rm -rf $d
say "$([ $fail = 0 ] && echo ok || echo FAILED): Book III builds against shwave.h alone and writes the same bytes"
exit $fail
