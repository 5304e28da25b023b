#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# run_fuzz.sh SECONDS [TARGET ...]    (make fuzz, make fuzz-smoke)
#
# Builds each libFuzzer target test/fuzz/fuzz_TARGET.c (default: all of them)
# with clang -fsanitize=fuzzer,address,undefined into build/fuzz/, and runs it
# for SECONDS (-max_total_time) on its working corpus build/fuzz/corpus_TARGET
# (kept between runs) seeded from test/fuzz/corpus_TARGET/, with the
# dictionary test/fuzz/TARGET.dict if there is one.
#
# One line per target: "ok - fuzz TARGET: ..." or "FAIL - fuzz TARGET: ..."
# followed by the reproducer's path and the end of the log (the stack).
# Exit status 1 if any target crashed, hung, leaked or failed to build.
# Without clang's libFuzzer runtime (Debian: libclang-rt-14-dev) it prints
# "skip - fuzz: ..." and exits 0.
#
# Environment: FUZZ_CC (clang), FUZZ_FLAGS (extra libFuzzer flags, e.g.
# -jobs=2 or -seed=1), FUZZ_TIMEOUT (seconds per input before it is a hang, 10),
# FUZZ_CPPFLAGS (e.g. -DFUZZ_RAW_COMMAND for fuzz_cli).
set -u
cd "$(dirname "$0")/../.." || exit 2
secs=${1:-60}
shift || true
cc=${FUZZ_CC:-clang}
timeout=${FUZZ_TIMEOUT:-10}
out=build/fuzz
mkdir -p "$out/artifacts"
[ -f build/.gitignore ] || echo '*' > build/.gitignore
cflags="-std=c99 -pedantic -Wall -Wextra -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined"

# Can $cc build a libFuzzer program?
printf '#include <stddef.h>\n#include <stdint.h>\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);\nint LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }\n' > "$out/probe.c"
if ! command -v "$cc" > /dev/null 2>&1 || ! "$cc" -fsanitize=fuzzer,address,undefined -o "$out/probe" "$out/probe.c" > "$out/probe.log" 2>&1; then
  echo "skip - fuzz: $cc cannot link -fsanitize=fuzzer,address,undefined (install clang and libclang-rt-14-dev); see $out/probe.log"
  exit 0
fi
rm -f "$out/probe" "$out/probe.c" "$out/probe.log"

if [ $# -eq 0 ]; then
  for f in test/fuzz/fuzz_*.c; do
    [ -e "$f" ] || continue
    t=${f#test/fuzz/fuzz_}
    set -- "$@" "${t%.c}"
  done
fi

export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
status=0
for t in "$@"; do
  src=test/fuzz/fuzz_$t.c bin=$out/fuzz_$t log=$out/fuzz_$t.log
  # shellcheck disable=SC2086
  if ! $cc $cflags ${FUZZ_CPPFLAGS:-} -o "$bin" "$src" -lm > "$out/fuzz_$t.build.log" 2>&1; then
    echo "FAIL - fuzz $t: build of $src failed:"
    sed -n '1,20s/^/    /p' "$out/fuzz_$t.build.log"
    status=1
    continue
  fi
  # compiler warnings are check-compilers' business: here they are only shown
  nwarn=$(grep -c 'warning:' "$out/fuzz_$t.build.log")
  warned=""
  [ "$nwarn" -eq 0 ] || warned=" ($nwarn compiler warning(s))"
  mkdir -p "$out/corpus_$t"
  seeds=()
  [ -d "test/fuzz/corpus_$t" ] && seeds=("test/fuzz/corpus_$t")
  dict=()
  [ -f "test/fuzz/$t.dict" ] && dict=("-dict=test/fuzz/$t.dict")
  before=$(find "$out/artifacts" -name "$t-*" | wc -l)
  # shellcheck disable=SC2086
  "$bin" -max_total_time="$secs" -timeout="$timeout" -rss_limit_mb=2048 -max_len=4096 \
    -print_final_stats=1 -artifact_prefix="$out/artifacts/$t-" "${dict[@]}" ${FUZZ_FLAGS:-} \
    "$out/corpus_$t" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  ncorp=$(find "$out/corpus_$t" -type f | wc -l)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
  if [ "$rc" -eq 0 ]; then
    echo "ok - fuzz $t: ${secs} s, ${runs:-?} runs (${rate:-?}/s), ${cov:-cov: ?}, corpus $ncorp inputs, no crash, hang or leak$warned"
    [ -z "$warned" ] || grep 'warning:' "$out/fuzz_$t.build.log" | sed -n '1,10s/^/    /p'
    continue
  fi
  status=1
  new=$(find "$out/artifacts" -name "$t-*" -newer "$bin" | sort)
  echo "FAIL - fuzz $t: libFuzzer exit status $rc after ${runs:-?} runs; $(($(find "$out/artifacts" -name "$t-*" | wc -l) - before)) new reproducer(s):"
  for a in $new; do
    echo "    $a   (replay: $bin $a)"
    od -c "$a" | sed -n '1,4s/^/      /p'
  done
  grep -n -m 1 -E 'ERROR: |SUMMARY: |runtime error|contract broken|deadly signal' "$log" | sed 's/^/    /'
  grep -E '^ +#[0-9]+ ' "$log" | sed -n '1,25s/^/    /p'
  echo "    (full log: $log)"
done
exit $status
