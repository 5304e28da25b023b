#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# gcell_fem.sh -- the FreeFEM reference of a general cell (issue 19): the
# mesh study and Richardson extrapolation of run_fem.sh, solved by gcell.edp
# (any stubs on either face, each of its own material).
#
#   bash test/fem/gcell_fem.sh CELL.csv OUT.csv [run_fem.sh options] -- [gcell.edp arguments]
#   bash test/fem/gcell_fem.sh all     # regenerate results/gcell_*.csv
#
# CELL.csv is a shwave --cell file (face,x_center_m,width_m,height_m[,mu_Pa,
# rho_kg_m3]; empty material: the plate's, -mu/-rho or aluminium); it is
# written for gcell.edp as "J" then J lines "face x w d mu rho".
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
TOP="$HERE/../.."
if [ "${1:-}" = "all" ]; then
  R="$HERE/results"
  run() { local name="$1" cell="$2"; shift 2; local t0=$SECONDS
          bash "$HERE/gcell_fem.sh" "$TOP/data/cells/$cell.csv" "$R/$name.csv" "$@"
          echo "$name: $((SECONDS - t0)) s" | tee -a "$R/timing.txt"; }
  run gcell_dimer_K0.5     dimer     -- -K 0.5
  run gcell_irregular_K0.3 irregular -- -K 0.3
  run gcell_soft_K1        soft      -- -K 1
  run gcell_glide_K0.6     glide     -- -K 0.6
  exit 0
fi
CELL="$1" OUT="$2"; shift 2
MU=26.32e9 RHO=2700
args=("$@")
for ((i = 0; i < ${#args[@]} - 1; i++)); do
  [ "${args[i]}" = "-mu" ] && MU="${args[i+1]}"
  [ "${args[i]}" = "-rho" ] && RHO="${args[i+1]}"
done
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
awk -F, -v mu="$MU" -v rho="$RHO" '
  /^[ \t]*#/ || /^[ \t]*$/ { next }
  !hdr { hdr = 1; next }
  { m = ($5 == "") ? mu : $5; r = ($6 == "") ? rho : $6
    line[++n] = (($1 == "up") ? 1 : -1) " " $2 " " $3 " " $4 " " m " " r }
  END { print n; for (i = 1; i <= n; i++) print line[i] }' "$CELL" > "$TMP/stubs.txt"
opts=() rest=()
seen=0
for a in "$@"; do
  if [ $seen = 0 ] && [ "$a" = "--" ]; then seen=1; continue; fi
  if [ $seen = 0 ]; then opts+=("$a"); else rest+=("$a"); fi
done
EDP="$HERE/gcell.edp" bash "$HERE/run_fem.sh" -o "$OUT" "${opts[@]}" -- -stubs "$TMP/stubs.txt" "${rest[@]}"
