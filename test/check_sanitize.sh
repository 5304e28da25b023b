#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make check-sanitize: the whole suite with AddressSanitizer (leak detection
# on) and UndefinedBehaviorSanitizer, built by clang if it has the sanitizer
# runtimes, else by gcc (SAN_CC=... to choose).  Both ./shwave and the test
# runner are instrumented; reports of every process go to build/asan/san/.
# Fails if a test fails or a sanitizer reports anything.
set -u
cd "$(dirname "$0")/.." || exit 2
mkdir -p build
[ -f build/.gitignore ] || echo '*' > build/.gitignore
flags="-std=c99 -pedantic -Wall -Wextra -fsanitize=address,undefined -fno-omit-frame-pointer -g -O1"

probe() {  # probe CC: can it build and run a sanitized program?
  command -v "$1" > /dev/null 2>&1 || return 1
  printf 'int main(void) { return 0; }\n' > build/san-probe.c
  "$1" -fsanitize=address,undefined -o build/san-probe build/san-probe.c > /dev/null 2>&1 &&
    ./build/san-probe > /dev/null 2>&1
}
cc=${SAN_CC:-}
if [ -z "$cc" ]; then
  for c in clang gcc; do
    if probe "$c"; then cc=$c; break; fi
  done
fi
rm -f build/san-probe build/san-probe.c
if [ -z "$cc" ]; then
  echo "skip - check-sanitize: neither clang nor gcc can link -fsanitize=address,undefined (install libclang-rt-14-dev, or libasan/libubsan)"
  exit 0
fi
# compiler warnings are check-compilers' business: here they are only shown
SHW_HOSTILE_ALL=1 \
CHECK_WARNINGS_FATAL=${CHECK_WARNINGS_FATAL:-0} \
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1} \
  exec ./test/check_build.sh asan "$cc" "$flags"
