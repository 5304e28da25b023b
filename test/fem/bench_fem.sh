#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Part of make bench: shwave --converge --tol 1e-5 against one FreeFEM P2
# solve of about 17,000 unknowns (n = 40, graded mesh: test/fem/cell.edp),
# both for the Fig. 2(a) cell at kl/pi = 1, timed side by side (medians of 3).
# The FEM's error at that mesh is ~1e-7 to 1e-6 here (graded towards the
# corners); a uniform P2 mesh of that size reaches only ~1e-4.
set -euo pipefail
cd "$(dirname "$0")/../.."
FF=""
for c in FreeFem++-nw FreeFem++; do command -v $c > /dev/null 2>&1 && { FF=$c; break; }; done
[ -n "$FF" ] || { echo "FreeFEM not installed: no side-by-side timing"; exit 0; }
med() {
  local i t0 t1
  for i in 1 2 3; do
    t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l
  done | sort -g | awk 'NR == 2'
}
tf=$(med $FF -v 0 test/fem/cell.edp -K 1 -d 0.002 -w 0.002 -n 40 -nev 8)
ts=$(med ./shwave roots --k 1 --converge --tol 1e-5 --d 0.002 --w 0.002 --quiet)
ndof=$($FF -v 0 test/fem/cell.edp -K 1 -d 0.002 -w 0.002 -n 40 -nev 8 2>/dev/null | awk -F, '/^MESH/ {print $4}')
printf '%-58s %10.4f s\n' "FreeFEM P2, $ndof unknowns, 8 eigenvalues, kl/pi = 1" "$tf"
printf '%-58s %10.4f s\n' "shwave --converge --tol 1e-5 (corner-exact), same cell and k" "$ts"
printf '%-58s %10.1fx\n' "  ratio FreeFEM / shwave" "$(echo "$tf / $ts" | bc -l)"
# 1e-8: the FreeFEM reference itself (4 graded meshes and Richardson
# extrapolation, run_fem.sh: err ~1e-8 relative) once, against --tol 1e-8.
tmpf=$(mktemp -d)
t0=$(date +%s.%N); bash test/fem/run_fem.sh -o "$tmpf/ref.csv" -- -K 1 -d 0.002 -w 0.002 > /dev/null 2>&1; t1=$(date +%s.%N)
tf8=$(echo "$t1 - $t0" | bc -l)
ts8=$(med ./shwave roots --k 1 --converge --tol 1e-8 --d 0.002 --w 0.002 --quiet)
fe=$(awk -F, 'NR > 1 && $3 / $2 > m { m = $3 / $2 } END { printf "%.1e", m }' "$tmpf/ref.csv")
rm -rf "$tmpf"
printf '%-58s %10.4f s\n' "FreeFEM mesh-extrapolated (run_fem.sh, max err $fe rel.)" "$tf8"
printf '%-58s %10.4f s\n' "shwave --converge --tol 1e-8, same cell and k" "$ts8"
printf '%-58s %10.1fx\n' "  ratio FreeFEM / shwave" "$(echo "$tf8 / $ts8" | bc -l)"
