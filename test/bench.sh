#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# make bench: medians of repeated wall-clock timings, one line per job, and
# the ratio where two methods do the same job.  Timings on shared machines
# are noisy: compare ratios measured in the same run, not absolute times.
set -euo pipefail
cd "$(dirname "$0")/.."
R=${BENCH_REPEAT:-7}
exe=./shwave
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# median wall time (s) of R runs of the command "$@"
median() {
  local i t0 t1
  for ((i = 0; i < R; i++)); do
    t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l
  done | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'
}
line() { printf '%-58s %10.4f s\n' "$1" "$2"; }

./test/provenance.sh "make bench: wall-clock medians"  # compiler, flags, machine, commit (issue 12)
echo "shwave $($exe --version | cut -d' ' -f2) benchmark, median of $R runs, $(uname -m), $(nproc) cores, $(date -u +%Y-%m-%d)"
fig2a="bands --kpts 51 --N 3 --d 0.002 --w 0.002 --quiet"
t_count=$(median $exe $fig2a --out $tmp/count.csv)
t_scan=$(median $exe $fig2a --method scan --out $tmp/scan.csv)
$exe $fig2a --out $tmp/count.csv; $exe $fig2a --method scan --out $tmp/scan.csv
same=$(paste -d, $tmp/count.csv $tmp/scan.csv | awk -F, 'NR > 1 { d = $3 - $7; if (d < 0) d = -d; if ($3 > 0) d /= $3; if (d > m) m = d; if ($1 != $5 || $2 != $6 || $4 != $8) bad = 1 }
  END { if (bad) print "DIFFERENT"; else printf "max rel. difference %.1e", m }')
line "Fig. 2(a) bands, 51 k, N = 3, --method count (default)" "$t_count"
line "Fig. 2(a) bands, 51 k, N = 3, --method scan (df = 250 Hz)" "$t_scan"
printf '%-58s %10.1fx  (same roots: %s)\n' "  ratio scan / count" "$(echo "$t_scan / $t_count" | bc -l)" "$same"
for cell in "0.002 0.002 a" "0.002 0.005 b" "0.006 0.005 c"; do
  set -- $cell
  t=$(median $exe roots --k 1 --converge --tol 1e-7 --d $1 --w $2 --quiet)
  line "Fig. 2($3) converged roots, kl/pi = 1, --tol 1e-7" "$t"
done
t=$(median $exe roots --k 1 --converge --basis paper --tol 1e-4 --d 0.002 --w 0.002 --quiet)
line "Fig. 2(a) converged roots, kl/pi = 1, --tol 1e-4, paper basis" "$t"
# Issue 15: the corner-exact basis, every root below 500 kHz to 1e-9, one k
# point each, for the cells of the tests and three the tests never saw (a
# one-sided stub, unequal stubs without a common width step, tall stubs);
# the paper basis' extrapolation beside it (to 1e-4, once: with its honest bars of issue 23
# it does not reach 1e-7 by N = 400).
echo "converged roots below 500 kHz, one k point (issue 15 targets: edge < 50 ms per k)"
printf '%-44s %12s %12s %9s\n' "  cell, kl/pi" "edge 1e-9" "paper 1e-4" "ratio"
while read -r name K geo; do
  te=$(median $exe roots --k $K --converge --tol 1e-9 $geo --quiet)
  t0=$(date +%s.%N)
  if timeout 120 $exe roots --k $K --converge --basis paper --tol 1e-4 $geo --quiet > /dev/null 2>&1; then
    tp=$(echo "$(date +%s.%N) - $t0" | bc -l)
    printf '%-44s %10.4f s %10.3f s %8.0fx\n' "  $name, $K" "$te" "$tp" "$(echo "$tp / $te" | bc -l)"
  else
    printf '%-44s %10.4f s %12s\n' "  $name, $K" "$te" "> 120 s"
  fi
done <<'CELLS'
fig2a 1 --d 0.002 --w 0.002
fig2b 0.5 --d 0.002 --w 0.005
fig2c 0 --d 0.006 --w 0.005
table2 1 --d 0.008 --w 0.005
unequal(tests) 0.5 --d-up 0.003 --w-up 0.004 --d-down 0.001 --w-down 0.007
one-sided 0.2 --d-up 0.003 --w-up 0.004 --d-down 0 --w-down 0
unequal(0.25,0.8) 0.2 --d-up 0.005 --w-up 0.0025 --d-down 0.0015 --w-down 0.008
tall(d=1.2l,w=0.9l) 0.5 --d 0.012 --w 0.009
CELLS
# Issue 19: the corner-exact basis of general cells (Part 12b), every root below 500 kHz to 1e-9 at
# one k point, for the cells of data/cells (targets: the dimer and the soft-stub cell under 0.1 s per k).
if $exe roots --help 2>&1 | grep -q -- '--cell' && [ -d data/cells ]; then
  echo "general cells, converged roots below 500 kHz, one k point (issue 19 target: under 0.1 s per k)"
  for cell in dimer soft glide irregular; do
    [ -f data/cells/$cell.csv ] || continue
    for K in 0.5 1; do
      t=$(median $exe roots --cell data/cells/$cell.csv --k $K --converge --tol 1e-9 --quiet)
      n=$($exe roots --cell data/cells/$cell.csv --k $K --converge --tol 1e-9 --quiet | tail -n +2 | wc -l)
      line "  $cell, kl/pi = $K, --tol 1e-9 ($n roots)" "$t"
    done
  done
  t=$(median $exe roots --k 0.5 --converge --tol 1e-9 --quiet)
  line "  the paper's cell (Fig. 2(a)), kl/pi = 0.5, for scale" "$t"
  # converged gap edges of general cells (gaps --cell --converge, corner-exact), 51 k points
  for cell in soft dimer; do
    [ -f data/cells/$cell.csv ] || continue
    fm=500e3; [ $cell = soft ] && fm=200e3
    line "  gaps --converge --tol 1e-9, $cell, 51 k, fmax $fm" "$(median $exe gaps --cell data/cells/$cell.csv --fmax $fm --converge --tol 1e-9 --quiet)"
  done
else
  echo "general cells (issue 19): skipped, this build has no roots --cell"
fi
if $exe graded --help > /dev/null 2>&1; then
  t=$(median $exe graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --quiet --out $tmp/g.csv)
  line "Case 1 graded plate, 20-200 kHz, 181 frequencies" "$t"
  # issue 15 part 2: the edge basis at --M0 8 is within 1e-5 in |u| of --M0 64 (target: under 0.5 s)
  t=$(median $exe graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --M0 8 --quiet --out $tmp/g8.csv)
  $exe graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --M0 64 --quiet --out $tmp/g64.csv
  conv=$(paste -d, $tmp/g8.csv $tmp/g64.csv | awk -F, 'NR > 1 { for (j = 2; j <= 6; j++) { d = $j - $(j + 8); if (d < 0) d = -d; if (d > m) m = d } }
    END { printf "max |u(M0 8) - u(M0 64)| %.1e", m }')
  line "Case 1 graded plate, 181 frequencies, --M0 8 (edge basis)" "$t"
  printf '%-58s %s\n' "  converged:" "$conv"
  t=$(median $exe graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --basis paper --quiet --out $tmp/gp.csv)
  line "Case 1 graded plate, 181 frequencies, --basis paper" "$t"
fi
if $exe pulse --help > /dev/null 2>&1; then
  t=$(median $exe pulse --case 1 --f0 80e3 --receivers 0.4,0.8 --tmax 2e-3 --quiet --out $tmp/p.csv)
  line "Case 1 pulse, f0 = 80 kHz, 2 ms, two receivers" "$t"
fi
# Issue 22: reuse (shw_keep) and converged gaps; ratios measured here, in this run.
fig2a="--d 0.002 --w 0.002 --quiet"
t3=$(median $exe gaps --kpts 51 $fig2a)
te=$(median $exe gaps --kpts 51 --basis edge $fig2a)
line "gaps, Fig. 2(a), 51 k, N = 3" "$t3"
line "gaps, Fig. 2(a), 51 k, --basis edge (target: <= 5x N = 3)" "$te"
printf '%-58s %10.1fx\n' "  ratio edge / N = 3" "$(echo "$te / $t3" | bc -l)"
line "bands --converge, Fig. 2(a), 51 k, --tol 1e-9 (target 0.1 s)" "$(median $exe bands --converge --kpts 51 --tol 1e-9 $fig2a)"
line "gaps --converge, Fig. 2(a), 51 k, --tol 1e-7" "$(median $exe gaps --converge --kpts 51 $fig2a)"
t0=$(date +%s.%N)
if $exe sweep --converge --param d --from 0 --to 0.008 --steps 81 --kpts 41 --w 0.005 --tol 1e-7 --quiet > /dev/null 2>&1; then
  line "sweep --converge, Fig. 3 (81 x 41, tol 1e-7), once (target 5 s)" "$(echo "$(date +%s.%N) - $t0" | bc -l)"
else
  echo "sweep --converge, Fig. 3: failed (see README)"
fi
t3=$(median $exe sweep --param d --from 0 --to 0.008 --steps 81 --kpts 41 --w 0.005 --quiet)
line "sweep, Fig. 3 (81 x 41), N = 3 (make run's)" "$t3"
# Issue 20 item 5: the cost model's estimate (SHWAVE_COST_REPORT) against the median wall time.
echo "cost model: estimate / median wall time (target: within 3x both ways)"
while read -r cmd; do
  est=$(SHWAVE_COST_REPORT=1 $exe $cmd 2>&1 >/dev/null | sed -n 's/.*cost: estimated \([^ ]*\) s.*/\1/p' | head -1)
  t=$(median $exe $cmd)
  printf '  %-70s %9.4f s %9.4f s %6.2f\n' "$cmd" "$est" "$t" "$(echo "$est / $t" | bc -l)"
done <<'COST'
bands --kpts 51 --N 3 --d 0.002 --w 0.002 --quiet
roots --k 1 --converge --tol 1e-9 --d 0.012 --w 0.009 --quiet
roots --k 1 --converge --basis paper --tol 1e-4 --d 0.002 --w 0.002 --quiet
gaps --kpts 51 --d 0.002 --w 0.002 --basis edge --quiet
gaps --kpts 2000 --d 0.002 --w 0.002 --quiet
bands --converge --kpts 51 --d 0.002 --w 0.002 --quiet
sweep --param d --from 0 --to 0.008 --steps 81 --kpts 41 --w 0.005 --quiet
table --k 1 --d 0.002 --w 0.002 --nmax 6 --nhigh 40 --quiet
convergence --k 1 --band 1 --d 0.002 --w 0.002 --quiet
graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --quiet
graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --basis paper --quiet
pulse --case 1 --f0 80e3 --receivers 0.4,0.8 --tmax 2e-3 --quiet
cg --case 2 --freqs 60e3,80e3,100e3 --quiet
design --linear 80e3:0.70,120e3:0.30 --grade d --w 0.005 --quiet
cbands --case 1 --M0 8 --fmin 20e3 --fmax 200e3 --df 2e3 --quiet
COST
if $exe zak --help > /dev/null 2>&1; then  # issue 25: zak on a dimer cell, 6 bands (target: under 0.5 s)
  t=$(median $exe zak --quiet --out $tmp/z.csv)
  line "zak, Fig. 2(a) cell, 6 bands" "$t"
  if [ -f data/cells/dimer.csv ]; then
    t=$(median $exe zak --cell data/cells/dimer.csv --quiet --out $tmp/zd.csv)
    line "zak, dimer cell (data/cells/dimer.csv), 6 bands" "$t"
  fi
fi
if $exe interface --help > /dev/null 2>&1 && [ -f data/cells/dimer_far.csv ]; then  # issue 25: every state below 350 kHz (target: under 1 s)
  t=$(median $exe interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --fmax 350e3 --quiet --out $tmp/if.csv)
  line "interface, the two dimer cuts, every state below 350 kHz" "$t"
fi
R=3
t=$(median make -s run)
line "the whole make run (median of 3)" "$t"
test/fem/bench_fem.sh
