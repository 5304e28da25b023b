#!/usr/bin/env bash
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
t=$(median $exe roots --k 1 --converge --tol 1e-5 --d 0.002 --w 0.002 --quiet)
line "Fig. 2(a) converged roots, kl/pi = 1, --tol 1e-5" "$t"
if $exe graded --help > /dev/null 2>&1; then
  t=$(median $exe graded --case 1 --fmin 20e3 --fmax 200e3 --df 1e3 --quiet --out $tmp/g.csv)
  line "Case 1 graded plate, 20-200 kHz, 181 frequencies" "$t"
fi
if $exe pulse --help > /dev/null 2>&1; then
  t=$(median $exe pulse --case 1 --f0 80e3 --receivers 0.4,0.8 --tmax 2e-3 --quiet --out $tmp/p.csv)
  line "Case 1 pulse, f0 = 80 kHz, 2 ms, two receivers" "$t"
fi
R=3
t=$(median make -s run)
line "the whole make run (median of 3)" "$t"
test/fem/bench_fem.sh
