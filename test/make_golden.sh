#!/bin/sh
# Regenerates the golden files in data/.  Each file's first line is the exact
# command that made it; test/test_shwave reruns that line and compares.
set -e
cd "$(dirname "$0")/.."
gold() {
  file=$1; shift
  { echo "# command: shwave $*"; echo "# made by shwave $(./shwave --version | cut -d' ' -f2)"; ./shwave "$@" --quiet; } > "$file.tmp"
  mv "$file.tmp" "$file"
  echo "wrote $file"
}
gold data/table1.csv table --k 1 --d 0.002 --w 0.002 --nmax 6 --nhigh 40
gold data/table2.csv table --k 1 --d 0.008 --w 0.005 --nmax 6 --nhigh 40
gold data/fig2a_bands.csv bands --kpts 51 --d 0.002 --w 0.002
gold data/fig2b_bands.csv bands --kpts 51 --d 0.002 --w 0.005
gold data/fig2c_bands.csv bands --kpts 51 --d 0.006 --w 0.005
# Converged values with error bars: the Fig. 2 cells at kl/pi = 0, 0.5, 1 and
# the Table 2 cell at kl/pi = 1 (Table 1's cell is Fig. 2(a)).  converged_*:
# the corner-exact basis (the golden values, to 1e-9); paper_converged_*: the
# paper's basis extrapolated to N -> infinity (kept as an independent check).
for k in 0 0.5 1; do
  gold data/converged_fig2a_k$k.csv roots --k $k --converge --tol 1e-9 --d 0.002 --w 0.002
  gold data/converged_fig2b_k$k.csv roots --k $k --converge --tol 1e-9 --d 0.002 --w 0.005
  gold data/converged_fig2c_k$k.csv roots --k $k --converge --tol 1e-9 --d 0.006 --w 0.005
  gold data/paper_converged_fig2a_k$k.csv roots --k $k --converge --basis paper --tol 1e-7 --d 0.002 --w 0.002
  gold data/paper_converged_fig2b_k$k.csv roots --k $k --converge --basis paper --tol 1e-7 --d 0.002 --w 0.005
  gold data/paper_converged_fig2c_k$k.csv roots --k $k --converge --basis paper --tol 1e-7 --d 0.006 --w 0.005
done
gold data/converged_table2_k1.csv roots --k 1 --converge --tol 1e-9 --d 0.008 --w 0.005
gold data/paper_converged_table2_k1.csv roots --k 1 --converge --basis paper --tol 1e-7 --d 0.008 --w 0.005
