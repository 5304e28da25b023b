#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make check-compilers: the whole suite built by gcc -O0, gcc -O2, clang -O0
# and clang -O2 (-std=c99 -pedantic -Wall -Wextra; a warning is a failure),
# each into build/<cc>-<opt>/ with its own ./shwave, run in parallel
# (CHECK_JOBS at a time, default: the number of CPUs).  One line per
# configuration; exit 1 if any failed.  A missing compiler is skipped.
set -u
cd "$(dirname "$0")/.." || exit 2
mkdir -p build
[ -f build/.gitignore ] || echo '*' > build/.gitignore
std="-std=c99 -pedantic -Wall -Wextra"
jobs=${CHECK_JOBS:-$(getconf _NPROCESSORS_ONLN 2> /dev/null || echo 2)}
configs=${CHECK_CONFIGS:-"gcc:-O0 gcc:-O2 clang:-O0 clang:-O2"}

names=()
running=0
for c in $configs; do
  cc=${c%%:*} opt=${c#*:}
  name=$cc$opt
  names+=("$name")
  if ! command -v "$cc" > /dev/null 2>&1; then
    echo "skip - $name: $cc not found" > "build/$name.result"
    continue
  fi
  ./test/check_build.sh "$name" "$cc" "$std $opt" > "build/$name.result" 2>&1 &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait

status=0
for name in "${names[@]}"; do
  cat "build/$name.result"
  grep -q '^FAIL' "build/$name.result" && status=1
  rm -f "build/$name.result"
done
exit $status
