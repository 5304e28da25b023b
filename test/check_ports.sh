#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make check-ports: the program on other C99 platforms (issue 20), one line per
# part, each skipped with a note when its tool is missing; exit 1 if any failed.
#   tcc, musl-gcc   shwave and the test runner built warning-free with
#                   -std=c99 -pedantic -Wall -Wextra, then the golden files byte for
#                   byte (make_golden.sh --check) and every PORTS_EVERY-th case of
#                   the hostile set (default 3; the whole suite under tcc takes
#                   8 min: too long for CI)
#   c99-fallback    gcc -DSHW_POSIX=0: the C99 fallback of Part 11 built warning-free,
#                   and the hostile set without the cases that need POSIX (the
#                   fallback's documented limits: links, closed descriptors,
#                   a file named relatively and absolutely); run as the user
#                   nobody when run as root, so that a fallback can never
#                   replace a file of /dev
#   mingw-w64       shwave.exe built warning-free by x86_64-w64-mingw32-gcc; under
#                   wine (wine, or Debian's /usr/lib/wine/wine64): the golden files
#                   byte for byte and every PORTS_WINE_EVERY-th case (default 20) of the
#                   hostile set that is not about POSIX paths (/dev/, links, closed
#                   descriptors), through test/wine_shwave.sh
# Builds into build/<name>/; PORTS_PARTS="tcc musl c99-fallback mingw-w64" (the
# default) chooses the parts.
set -u
cd "$(dirname "$0")/.." || exit 2
root=$(pwd)
mkdir -p build
[ -f build/.gitignore ] || echo '*' > build/.gitignore
std="-std=c99 -pedantic -Wall -Wextra -O2"
status=0
t0=$(date +%s)
every=${PORTS_EVERY:-3}
wevery=${PORTS_WINE_EVERY:-20}
posix_only='/dev/|>&-|link\.csv|\$PWD|dangling|fifo'

# build NAME CC EXTRA-FLAGS OUT SRC: compile, warnings counted as failure
build() {
  local log=build/$1/build.log
  # shellcheck disable=SC2086
  if ! $2 $std $3 -o "$4" "$5" -lm >> "$log" 2>&1; then echo "FAIL - $1: $2 failed on $5 (log: $log)"; sed -n '1,10s/^/    /p' "$log"; return 1; fi
  if grep -q 'warning:' "$log"; then echo "FAIL - $1: $2 warns on $5"; grep 'warning:' "$log" | sed -n '1,10s/^/    /p'; return 1; fi
}

# native NAME CC [EXTRA-FLAGS]: build, golden check, a share of the hostile set
native() {
  local name=$1 cc=$2 extra=${3:-} d=build/$1 g h
  if ! command -v "$cc" > /dev/null 2>&1; then echo "skip - $name: $cc not found"; return 0; fi
  rm -rf "$d"; mkdir -p "$d"
  build "$name" "$cc" "$extra" "$d/shwave" shwave.c || return 1
  build "$name" "$cc" "$extra" "$d/test_shwave" test/test_shwave.c || return 1
  g=$(SHWAVE=$d/shwave ./test/make_golden.sh --check 2>&1 | tail -n 1)
  h=$(HOSTILE_EVERY=$every ./test/hostile.sh "$d/shwave" 2>&1 | tail -n 4)
  case $g in ok*) ;; *) echo "FAIL - $name: $g"; return 1 ;; esac
  case $h in *", 0 broken") ;; *) echo "FAIL - $name: hostile set:"; printf '%s\n' "$h" | sed 's/^/    /'; return 1 ;; esac
  echo "ok - $name: warning-free, golden files byte for byte, ${h##*hostile: } (every ${every}th)"
}

# the C99 fallback (Part 11 with SHW_POSIX = 0) on this system
fallback() {
  local d=build/c99-fallback h runas=()
  if ! command -v gcc > /dev/null 2>&1; then echo "skip - c99-fallback: gcc not found"; return 0; fi
  rm -rf "$d"; mkdir -p "$d"
  build c99-fallback gcc "-DSHW_POSIX=0" "$d/shwave" shwave.c || return 1
  if [ "$(id -u)" = 0 ]; then
    if ! id nobody > /dev/null 2>&1; then echo "skip - c99-fallback: running as root without a user nobody"; return 0; fi
    chmod -R a+rX "$d" test
    runas=(su nobody -s /bin/bash -c)
    h=$(cd /tmp && "${runas[@]}" "HOSTILE_EVERY=$every HOSTILE_SKIP='$posix_only' '$root/test/hostile.sh' '$root/$d/shwave' '$root/test/hostile_cases.txt'" 2>&1 | tail -n 4)
  else
    h=$(HOSTILE_EVERY=$every HOSTILE_SKIP=$posix_only ./test/hostile.sh "$d/shwave" 2>&1 | tail -n 4)
  fi
  case $h in *", 0 broken") ;; *) echo "FAIL - c99-fallback: hostile set:"; printf '%s\n' "$h" | sed 's/^/    /'; return 1 ;; esac
  echo "ok - c99-fallback: gcc -DSHW_POSIX=0 warning-free, ${h##*hostile: } (portable ones, every ${every}th)"
}

# the Windows build, and under wine its golden files and hostile cases
windows() {
  local d=build/mingw-w64 cc=x86_64-w64-mingw32-gcc wine g h
  if ! command -v $cc > /dev/null 2>&1; then echo "skip - mingw-w64: $cc not found (apt-get install mingw-w64)"; return 0; fi
  rm -rf "$d"; mkdir -p "$d"
  build mingw-w64 $cc "" "$d/shwave.exe" shwave.c || return 1
  wine=$(command -v wine || command -v wine64 || { [ -x /usr/lib/wine/wine64 ] && echo /usr/lib/wine/wine64; })
  if [ -z "$wine" ]; then echo "ok - mingw-w64: shwave.exe warning-free (skip the run: no wine; apt-get install wine64)"; return 0; fi
  export WINE=$wine WINEPREFIX=${WINEPREFIX:-$root/build/wineprefix} WINEDEBUG=-all SHWAVE_EXE=$root/$d/shwave.exe
  "$(dirname "$wine")/wineserver" -p 2> /dev/null || wineserver -p 2> /dev/null  # one server for all the runs
  g=$(SHWAVE=./test/wine_shwave.sh ./test/make_golden.sh --check 2>&1 | tail -n 1)
  h=$(HOSTILE_EVERY=$wevery HOSTILE_SKIP=$posix_only ./test/hostile.sh ./test/wine_shwave.sh 2>&1 | tail -n 4)
  "$(dirname "$wine")/wineserver" -k 2> /dev/null || wineserver -k 2> /dev/null
  case $g in ok*) ;; *) echo "FAIL - mingw-w64 under wine: $g"; return 1 ;; esac
  case $h in *", 0 broken") ;; *) echo "FAIL - mingw-w64 under wine: hostile set:"; printf '%s\n' "$h" | sed 's/^/    /'; return 1 ;; esac
  echo "ok - mingw-w64: shwave.exe warning-free; under $(basename "$wine"): golden files byte for byte, ${h##*hostile: } (every ${wevery}th)"
}

for part in ${PORTS_PARTS:-tcc musl c99-fallback mingw-w64}; do
  case $part in
    tcc) native tcc tcc || status=1 ;;
    musl) native musl musl-gcc || status=1 ;;
    c99-fallback) fallback || status=1 ;;
    mingw-w64) windows || status=1 ;;
    *) echo "FAIL - $part: no such part (tcc, musl, c99-fallback, mingw-w64)"; status=1 ;;
  esac
done
echo "check-ports: $([ $status = 0 ] && echo ok || echo FAILED) in $(($(date +%s) - t0)) s"
exit $status
