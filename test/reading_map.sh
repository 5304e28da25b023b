#!/bin/sh
# SPDX-License-Identifier: MIT
# reading_map.sh -- rewrite the line counts of the reading map at the top of
# shwave.c ("**   Part 12b  966  ...") from the Part banners themselves: a Part
# runs from its banner ("/* Part N. ..." under a "/* ====" line) to the next
# banner or book end ("/* End of Book", "/* Book I. ").  test_book_rest checks
# the counts within 20%; run `make reading-map` after moving code between Parts.
set -eu
f=${1:-shwave.c}
tmp=$f.map$$
trap 'rm -f "$tmp"' EXIT HUP INT TERM
awk '
NR == FNR {
  if (prev ~ /^\/\* ====/ && match($0, /^\/\* Part [0-9]+[a-z]?\. /)) {
    name = substr($0, 9, RLENGTH - 10); start[++n] = FNR; nm[n] = name
  } else if ($0 ~ /^\/\* (End of Book|Book I+\. )/) { start[++n] = FNR; nm[n] = "" }
  prev = $0; last = FNR; next
}
FNR == 1 {
  for (i = 1; i <= n; i++) if (nm[i] != "") size[nm[i]] = (i < n ? start[i + 1] : last + 1) - start[i]
}
!body && /^#include/ { body = 1 }
!body && match($0, /^\*\*   Part [0-9]+[a-z]? +[0-9]+  /) {
  s = substr($0, 11, RLENGTH - 12); rest = substr($0, RLENGTH + 1)
  name = s; sub(/ .*/, "", name)
  if (name in size) {
    num = size[name] ""; pad = length(s) - length(name) - length(num); if (pad < 1) pad = 1
    printf "**   Part %s%*s%s  %s\n", name, pad, "", num, rest
    next
  }
}
{ print }
' "$f" "$f" > "$tmp"
if cmp -s "$f" "$tmp"; then echo "reading map: up to date"; else cat "$tmp" > "$f"; echo "reading map: line counts rewritten"; fi
