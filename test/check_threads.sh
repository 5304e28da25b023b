#!/bin/sh
# SPDX-License-Identifier: MIT
# check_threads.sh -- make check-threads: test/threads.c (the library from
# several threads at once, against the same jobs run one after the other),
# built with shwave.c and -pthread, and with -fsanitize=thread when the
# compiler ($CC, else clang, else cc) has ThreadSanitizer.  One line:
# "ok - threads: ..." or "FAIL - threads: ..." (or "skip - ..."); exit 0 or 1.
set -u
cd "$(dirname "$0")/.." || exit 2
cc=${CC:-}
[ -z "$cc" ] && { command -v clang > /dev/null 2>&1 && cc=clang || cc=cc; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave-threads.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
flags="-std=c99 -pedantic -Wall -Wextra -O1 -g -pthread -D_POSIX_C_SOURCE=200809L"
tsan=""
echo 'int main(void) { return 0; }' > "$tmp/t.c"
if $cc -fsanitize=thread -o "$tmp/t" "$tmp/t.c" > /dev/null 2>&1 && "$tmp/t" > /dev/null 2>&1; then tsan="-fsanitize=thread"; fi
# shellcheck disable=SC2086
if ! $cc $flags $tsan -DSHW_NO_MAIN -I. -o "$tmp/threads" test/threads.c shwave.c -lm > "$tmp/cc.log" 2>&1; then
  echo "FAIL - threads: build failed ($cc $flags $tsan)"; sed -n '1,20s/^/    /p' "$tmp/cc.log"; exit 1
fi
out=$(TSAN_OPTIONS="halt_on_error=1 exitcode=66" "$tmp/threads" 2> "$tmp/err.log")
rc=$?
if [ $rc -ne 0 ] || [ -s "$tmp/err.log" ]; then
  echo "FAIL - threads: exit $rc ${out:-}"; sed -n '1,30s/^/    /p' "$tmp/err.log"; exit 1
fi
echo "$out (${tsan:-no ThreadSanitizer}, $cc)"
