#!/bin/sh
# SPDX-License-Identifier: MIT
# ladder_ref.sh -- makes data/ladder/reference.csv, the reference of the
# error-bar ladder (issue 23; test/test_bars.c): builds test/ladder_ref.c
# and test/ladder_gref.c against shwave.c and runs them (about 15 s).  Run once, when the ladder or the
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
# the general-cell rungs (test/ladder_gref.c, about 10 s)
$cc $cflags -o "$tmp/ladder_gref" test/ladder_gref.c -lm
{ ./test/provenance.sh "the general-cell rungs of the error-bar ladder (test/ladder_ref.sh): 24 random cells of 2-4 stubs in gcells_stubs.csv, every root below 250 kHz of Part 12b at nedge = 32, ref_unc_Hz = |f(32) - f(24)|"
  "$tmp/ladder_gref" "$tmp/gcells_stubs.csv"; } > "$tmp/gcells_reference.csv"
{ ./test/provenance.sh "the general-cell rungs of the error-bar ladder (test/ladder_ref.sh): the stubs of 24 random cells (l = 10 mm, h = 2.5 mm, aluminium), one row per stub"
  cat "$tmp/gcells_stubs.csv"; } > "$tmp/gcells_stubs_p.csv"
mv "$tmp/gcells_stubs_p.csv" data/ladder/gcells_stubs.csv
mv "$tmp/gcells_reference.csv" data/ladder/gcells_reference.csv
echo "wrote data/ladder/gcells_stubs.csv, gcells_reference.csv ($(grep -c '^[0-9]' data/ladder/gcells_reference.csv) roots)"
