#!/bin/sh
# SPDX-License-Identifier: MIT
# ladder_ref.sh -- makes data/ladder/reference.csv, the reference of the
# error-bar ladder (issue 23; test/test_bars.c): builds test/ladder_ref.c
# against shwave.c and runs it (about 5 s).  Run once, when the ladder or the
# reference settings change; the file is committed, the test only reads it.
# Its first lines say how it was made (test/provenance.sh).
set -e
cd "$(dirname "$0")/.."
cc=${CC:-cc}
cflags=${CFLAGS:-$(sed -n 's/^CFLAGS *?= *//p' Makefile)}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave-ladder.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
$cc $cflags -o "$tmp/ladder_ref" test/ladder_ref.c -lm
mkdir -p data/ladder
{ ./test/provenance.sh "the error-bar ladder's reference (test/ladder_ref.sh): 36 random cells, every root below 250 kHz of the corner-exact basis at nedge = 32, ref_unc_Hz = |f(32) - f(24)|"
  "$tmp/ladder_ref"; } > "$tmp/reference.csv"
mv "$tmp/reference.csv" data/ladder/reference.csv
echo "wrote data/ladder/reference.csv ($(grep -c '^[0-9]' data/ladder/reference.csv) roots)"
