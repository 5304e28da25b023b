#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# check_build.sh NAME CC 'CFLAGS' [WRAPPER ...]
#
# Builds the program and the test runner with one compiler and one set of
# flags into build/NAME/ (never touching ./shwave or test/test_shwave), then
# runs the whole suite, `build/NAME/test_shwave build/NAME/shwave`, in the
# private directory build/NAME/run (the tree is linked there), so that checks
# can run in parallel and never collide with a `make test` in the tree (the
# runner writes its scratch files into its working directory).  WRAPPER, if
# given, is prepended to the runner's command line (e.g. valgrind ...).
#
# If CFLAGS contain -fsanitize, ASAN_OPTIONS / UBSAN_OPTIONS get a log_path
# under build/NAME/san/, so that a report from any process (the runner or a
# ./shwave it starts, whose stderr the runner captures and deletes) is kept;
# likewise a WRAPPER containing "valgrind" logs into build/NAME/vg/.
#
# Prints one line, "ok - NAME: ..." or "FAIL - NAME: ...", followed by the
# details of a failure; exit status 0 or 1.  Compiler warnings count as a
# failure (the code must be warning-free) unless CHECK_WARNINGS_FATAL=0, when
# they are only counted and shown.
set -u
cd "$(dirname "$0")/.." || exit 2
root=$(pwd)
if [ $# -lt 3 ]; then
  echo "usage: $0 NAME CC 'CFLAGS' [WRAPPER ...]" >&2
  exit 2
fi
name=$1 cc=$2 cflags=$3
shift 3
dir=$root/build/$name
rm -rf "$dir"
mkdir -p "$dir/run" "$dir/san" "$dir/vg"
[ -f "$root/build/.gitignore" ] || echo '*' > "$root/build/.gitignore"
# the tree, seen from the run directory (data/, test/fem/results/, ...), without
# the runner's scratch files test_* and without build/
for e in "$root"/*; do
  case ${e##*/} in build | test_*) continue ;; esac
  ln -s "$e" "$dir/run/${e##*/}"
done

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

t0=$(now)
# shellcheck disable=SC2086  # CFLAGS are words
if ! $cc $cflags -o "$dir/shwave" shwave.c -lm 2> "$dir/build.log" ||
   ! $cc $cflags -o "$dir/test_shwave" test/test_shwave.c -lm 2>> "$dir/build.log"; then
  echo "FAIL - $name: build failed: $cc $cflags (log: build/$name/build.log)"
  sed -n '1,30s/^/    /p' "$dir/build.log"
  exit 1
fi
t1=$(now)
nwarn=$(grep -c 'warning:' "$dir/build.log")

case " $cflags " in
  *-fsanitize*)
    export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}:log_path=$dir/san/asan"
    export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}:log_path=$dir/san/ubsan"
    ;;
esac
wrap=("$@")
case " $* " in
  *valgrind*) wrap=("$1" "--log-file=$dir/vg/vg.%p" "${@:2}") ;;
esac

(cd "$dir/run" && "${wrap[@]}" "$dir/test_shwave" "$dir/shwave") > "$dir/test.out" 2> "$dir/test.err"
rc=$?
t2=$(now)

summary=$(grep -E '^[0-9]+ passed, [0-9]+ failed$' "$dir/test.out" | tail -n 1)
nfailed=$(printf '%s\n' "$summary" | sed -n 's/^[0-9]* passed, \([0-9]*\) failed$/\1/p')
# sanitizer / valgrind reports: any non-empty log file
reports=$(find "$dir/san" "$dir/vg" -type f -size +0 2> /dev/null | sort)

why=""
note=""
if [ "$nwarn" -ne 0 ]; then
  if [ "${CHECK_WARNINGS_FATAL:-1}" = 0 ]; then note=", $nwarn compiler warning(s)"; else why="$why; $nwarn compiler warning(s)"; fi
fi
[ -n "$summary" ] || why="$why; no 'N passed, M failed' line (crashed?)"
[ -z "$nfailed" ] || [ "$nfailed" -eq 0 ] || why="$why; $nfailed test(s) failed"
[ "$rc" -eq 0 ] || why="$why; runner exit status $rc"
[ -z "$reports" ] || why="$why; $(printf '%s\n' "$reports" | wc -l) sanitizer/valgrind report file(s)"

timing="build $(secs "$t0" "$t1") s, run $(secs "$t1" "$t2") s"
if [ -z "$why" ]; then
  echo "ok - $name: $summary$note ($cc $cflags${*:+; under $1}; $timing)"
  [ "$nwarn" -eq 0 ] || grep 'warning:' "$dir/build.log" | sed -n '1,10s/^/    /p'
  exit 0
fi
echo "FAIL - $name: ${summary:-no summary}${why} ($cc $cflags${*:+; under $1}; $timing)"
[ "$nwarn" -eq 0 ] || grep 'warning:' "$dir/build.log" | sed -n '1,10s/^/    /p'
grep '^FAIL' "$dir/test.out" | sed -n '1,20s/^/    /p'
[ -n "$summary" ] || tail -n 5 "$dir/test.err" | sed 's/^/    stderr: /'
for f in $reports; do
  echo "    --- ${f#"$root"/} ---"
  sed -n '1,60s/^/    /p' "$f"
done
exit 1
