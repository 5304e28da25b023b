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
