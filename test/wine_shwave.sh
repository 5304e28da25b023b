#!/bin/sh
# SPDX-License-Identifier: MIT
# wine_shwave.sh ARGS...: runs the Windows build (SHWAVE_EXE, default
# build/mingw-w64/shwave.exe) under wine with ARGS, as if it were ./shwave:
# the exit status is the program's, stdout and stderr lose the CR of
# Windows' text mode (the files the program writes are binary, unchanged).
# Used by test/check_ports.sh for the golden files and the hostile set.
exe=${SHWAVE_EXE:-$(dirname "$0")/../build/mingw-w64/shwave.exe}
wine=${WINE:-wine}
tmp=${TMPDIR:-/tmp}/shwave-wine.$$
WINEDEBUG=-all "$wine" "$exe" "$@" > "$tmp.out" 2> "$tmp.err"
rc=$?
tr -d '\r' < "$tmp.out"
tr -d '\r' < "$tmp.err" >&2
rm -f "$tmp.out" "$tmp.err"
exit $rc
