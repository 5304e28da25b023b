#!/bin/sh
# SPDX-License-Identifier: MIT
# make_golden.sh -- the golden files of data/: regenerates them (make golden)
# or checks that they are reproduced byte for byte (--check; make test).
#
# Every golden file starts with two comment lines, then the output of the
# command:
#     # command: shwave <the exact arguments>
#     # made by shwave <SHW_VERSION>, results generation <SHW_RESULTS_GENERATION>
# The identity of the code is the version and the results generation of
# shwave.h, not a hash of the source: a hash changes with every edit (a
# comment, a refactoring), which would force regenerating the files on every
# commit and make the record meaningless.  The generation is raised on
# purpose, with a line in CHANGES, whenever a change of the code changes any
# number in these files; this script refuses to write changed numbers under
# an unchanged generation, and --check fails on any byte difference, so a
# change of results cannot pass unnoticed.
#
#   test/make_golden.sh           regenerate data/*.csv (review `git diff data/`)
#   test/make_golden.sh --check   regenerate into a temporary directory and
#                                 compare: prints one line "ok - golden: ..."
#                                 or "FAIL - golden: ...", exit 0 or 1
#
# Regenerating also writes data/PROVENANCE (compiler, flags, machine, date,
# commit: see test/provenance.sh).  It describes how the files were last
# made; it is not compared (the results do not depend on it on one platform).
# The environment variables CC and CFLAGS name the build (make passes them).
# Takes about 4 s of CPU (25 files; the twenty converged ones are most of it).
set -e
cd "$(dirname "$0")/.."
mode=write
[ "${1:-}" = "--check" ] && mode=check
exe=${SHWAVE:-./shwave}  # another build can be checked: SHWAVE=path/to/shwave
version=$(sed -n 's/^#define SHW_VERSION "\(.*\)"/\1/p' shwave.h)
generation=$(sed -n 's/^#define SHW_RESULTS_GENERATION \([0-9]*\).*/\1/p' shwave.h)
[ "$($exe --version)" = "shwave $version" ] || { echo "FAIL - golden: $exe --version is not shwave $version (rebuild)"; exit 1; }
if [ "$mode" = write ] && ! grep -q "results generation $generation\b" CHANGES; then
  echo "make_golden: CHANGES has no entry for results generation $generation (say there what changed)" >&2
  exit 1
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave-golden.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
nfiles=0
bad=""
listed=" "

# gold FILE ARGS...: make FILE from `shwave ARGS --quiet`, then write or check it.
gold() {
  file=$1; shift
  nfiles=$((nfiles + 1))
  listed="$listed$file "
  out=$tmp/$(basename "$file")
  { echo "# command: shwave $*"; echo "# made by shwave $version, results generation $generation"
    $exe "$@" --quiet; } > "$out" || { bad="$bad $file (the command failed)"; return 0; }
  if [ "$mode" = check ]; then
    if ! cmp -s "$out" "$file"; then
      line=$(cmp "$out" "$file" 2>&1 | sed -n 's/.* line \([0-9]*\).*/\1/p')
      bad="$bad $file (line ${line:-?})"
    fi
    return 0
  fi
  if [ -f "$file" ]; then
    old_gen=$(sed -n '2s/.*results generation \([0-9]*\).*/\1/p' "$file")
    tail -n +3 "$out" > "$out.new"; tail -n +3 "$file" > "$out.old"
    if ! cmp -s "$out.new" "$out.old" && [ "${old_gen:-1}" -ge "$generation" ]; then
      bad="$bad $file"
      return 0
    fi
  fi
  cp "$out" "$file.tmp" && mv "$file.tmp" "$file"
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

# every CSV of data/ must be one of the above (no golden file without its command)
for f in data/*.csv; do
  case "$listed" in *" $f "*) ;; *) bad="$bad $f (not made by this script)";; esac
done

if [ "$mode" = check ]; then
  if [ -n "$bad" ]; then
    echo "FAIL - golden: regenerated files differ from data/:$bad (if the change is intended: raise SHW_RESULTS_GENERATION, add a line to CHANGES, make golden)"
    exit 1
  fi
  echo "ok - golden: all $nfiles files of data/ regenerated byte for byte (shwave $version, results generation $generation)"
  exit 0
fi
if [ -n "$bad" ]; then
  echo "make_golden: the numbers changed under results generation $generation in:$bad" >&2
  echo "make_golden: if that is intended, raise SHW_RESULTS_GENERATION in shwave.h, say why in CHANGES, and rerun (nothing of those files was written)" >&2
  exit 1
fi
./test/provenance.sh "golden files of data/ (make golden)" > data/PROVENANCE
echo "wrote data/PROVENANCE"
