#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make validate: the paper's Fig. 2 check, done with an independent FEM.
#
# For the three Fig. 2 cells and kl/pi = 0, 0.25, 0.5, 0.75, 1, FreeFEM (P2,
# meshes graded to the stub corners, 3 levels, Richardson-extrapolated in
# mesh size: test/fem/run_fem.sh) gives the eigenfrequencies; shwave draws
# its band diagram with those points overlaid (out/validate/fig2X.svg) and
# this script prints, per band, the largest relative difference between the
# FEM and (1) shwave at the paper's N = 3, (2) shwave --converge.  (1) is the
# modal truncation error of N = 3; (2) must sit inside the error bars.
# FreeFEM is a test-time tool: without it this prints a note and exits 0.
set -euo pipefail
cd "$(dirname "$0")/../.."
if ! command -v FreeFem++-nw > /dev/null 2>&1 && ! command -v FreeFem++ > /dev/null 2>&1; then
  echo "validate: freefem++ not installed (apt-get install freefem++); nothing to compare"
  exit 0
fi
make -s shwave
out=out/validate
mkdir -p $out
Ks="0 0.25 0.5 0.75 1"
for cell in "a 0.002 0.002" "b 0.002 0.005" "c 0.006 0.005"; do
  set -- $cell
  name=$1 d=$2 w=$3
  echo "k,f_Hz,err_Hz,mode" > $out/fem_fig2$name.csv
  : > $out/shw_fig2$name.csv
  for K in $Ks; do
    bash test/fem/run_fem.sh -o $out/fem_fig2${name}_K$K.csv -levels 3 -n0 20 -fmax 500e3 -- -K $K -d $d -w $w > /dev/null
    awk -F, -v K=$K 'NR > 1 { print K "," $2 "," $3 "," $1 }' $out/fem_fig2${name}_K$K.csv >> $out/fem_fig2$name.csv
    ./shwave roots --k $K --N 3 --d $d --w $w --quiet | awk -F, -v K=$K 'NR > 1 { print K ",N3," $1 "," $2 }' >> $out/shw_fig2$name.csv
    ./shwave roots --k $K --converge --d $d --w $w --quiet | awk -F, -v K=$K 'NR > 1 { print K ",conv," $1 "," $2 "," $4 }' >> $out/shw_fig2$name.csv
  done
  ./shwave bands --kpts 41 --d $d --w $w --quiet --out $out/bands_fig2$name.csv --svg $out/fig2$name.svg \
    --overlay $out/fem_fig2$name.csv
  echo "Fig. 2($name) d = $d m, w = $w m: largest |f_FEM - f_shwave| / f over kl/pi = $Ks"
  awk -F, 'FNR == NR { if (FNR > 1) { fem[$1 "," $4] = $2; err[$1 "," $4] = $3; bands[$4] = 1 } next }
    { key = $1 "," $3; if (!(key in fem)) next; d = fem[key] - $4; if (d < 0) d = -d; r = fem[key] > 0 ? d / fem[key] : 0
      if ($2 == "N3") { if (r > n3[$3]) n3[$3] = r }
      else { if (r > cv[$3]) cv[$3] = r; e = err[key] / (fem[key] > 0 ? fem[key] : 1); if (e > fe[$3]) fe[$3] = e
             if (d > err[key] + $5 + 1e-12 * fem[key]) bad = 1 } }
    END { printf "  %-5s %-16s %-20s %-14s\n", "band", "vs N = 3", "vs --converge", "FEM error bar"
          for (b = 1; b in bands; b++) printf "  %-5d %-16.2e %-20.2e %-14.2e\n", b, n3[b], cv[b], fe[b]
          if (bad) print "  FAIL: a converged value lies outside the combined error bars"; else print "  all converged values inside the combined error bars" }' \
    $out/fem_fig2$name.csv $out/shw_fig2$name.csv
done
echo "pictures: $out/fig2a.svg $out/fig2b.svg $out/fig2c.svg (crosses: FreeFEM)"
