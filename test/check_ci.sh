#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make check-ci: the checks cheap enough for CI, about 10-13 min on 2 cores:
#   check-sanitize (ASan + UBSan: the suite, and every 3rd case of the hostile set with
#   every "(always)" section; make check-sanitize alone runs the whole set) beside
#   check-valgrind (about 3.5 min), then, beside the sanitizers, a -Werror build with
#   gcc -O2 (make test is gcc -O2's run) and the suite with clang -O2 (the -O0 builds:
#   make check-compilers), then check-ports (tcc, musl-gcc, the C99 fallback
#   -DSHW_POSIX=0, mingw-w64 under wine: about 4 min) on the core they leave; after the
#   sanitizers, fuzz-smoke (10 s per target), install-test, check-threads (about 5 s),
#   check-program (Book III built against shwave.h alone, about 15 s) and check-readme
#   (README.md executed, and every --help default checked against the command's behaviour).
# Every step runs and reports even if an earlier one failed; one result line
# per step (details of failures below it); exit 1 if any failed.
set -u
cd "$(dirname "$0")/.." || exit 2
mkdir -p build
[ -f build/.gitignore ] || echo '*' > build/.gitignore
t0=$(date +%s)
status=0
# the sanitizer run takes every 3rd case of the hostile set (and every "(always)" section):
# make check-sanitize alone runs all of it
SHW_HOSTILE_EVERY=${SHW_HOSTILE_EVERY:-3} ./test/check_sanitize.sh > build/ci-sanitize.txt 2>&1 &
p1=$!
./test/check_valgrind.sh > build/ci-valgrind.txt 2>&1 &
p2=$!
# valgrind ends first (about 3 min against 5 for the sanitizers with the hostile
# set): the compiler builds start then, beside the sanitizer run
wait $p2 || status=1
# gcc -O2 with these flags is make test's own build (.ci/run runs it first): here only its
# warnings are checked (-Werror, the library, the program and the runner); clang -O2 runs the suite
{ gflags="-std=c99 -pedantic -Wall -Wextra -O2 -Werror"
  if ! command -v gcc > /dev/null 2>&1; then echo "skip - gcc-O2: gcc not found"
  elif gcc $gflags -c -o build/ci-gcc-shwave.o shwave.c && gcc $gflags -fsyntax-only test/test_shwave.c; then
    echo "ok - gcc-O2: warning-free with -Werror (shwave.c, test/test_shwave.c); the suite's gcc -O2 run is make test's"
  else echo "FAIL - gcc-O2: warnings (above)"; false; fi; rm -f build/ci-gcc-shwave.o; } > build/ci-compilers.txt 2>&1 || status=1
CHECK_CONFIGS="clang:-O2" ./test/check_compilers.sh >> build/ci-compilers.txt 2>&1 || status=1
# check-ports (tcc, musl, the C99 fallback, mingw-w64 under wine; about 4 min) on the core
# the compilers leave, beside the end of the sanitizer run and the steps after it
./test/check_ports.sh > build/ci-ports.txt 2>&1 &
p3=$!
wait $p1 || status=1
cat build/ci-sanitize.txt build/ci-valgrind.txt build/ci-compilers.txt
./test/fuzz/run_fuzz.sh 10 || status=1
./test/install_test.sh || status=1
./test/check_threads.sh || status=1
./test/check_program.sh || status=1
make --no-print-directory check-readme > build/ci-readme.txt 2>&1 || status=1  # README executed (issue 20)
grep -v '^\./test/' build/ci-readme.txt
wait $p3 || status=1
cat build/ci-ports.txt; rm -f build/ci-readme.txt build/ci-ports.txt
rm -f build/ci-sanitize.txt build/ci-valgrind.txt build/ci-compilers.txt
echo "check-ci: $([ $status = 0 ] && echo ok || echo FAILED) in $(($(date +%s) - t0)) s"
exit $status
