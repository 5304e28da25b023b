#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# run_fem.sh -- mesh-convergence study + Richardson extrapolation of the
# FreeFEM unit-cell eigenfrequencies (cell.edp).
#
#   bash run_fem.sh [options] -- [cell.edp arguments]
#   bash run_fem.sh all            # regenerate every case in results/
#
# options:
#   -o FILE      output CSV (default: results/case.csv)
#   -n0 N        coarsest mesh parameter n (H = l/n)        (default 28.2842712)
#   -ratio R     refinement ratio between levels             (default 1.41421356)
#   -levels L    number of levels, >= 3                       (default 4)
#   -nev M       eigenvalues per level                        (default 8)
#   -fmax F      keep only modes below F Hz in the CSV        (default 500e3)
#   -pnom P      theoretical order used as fallback/check     (default 4)
#
# Output FILE: header mode,f_Hz,err_Hz,h1_Hz,h2_Hz,h3_Hz where f_Hz is the
# Richardson extrapolation from the three finest levels (order estimated from
# them), err_Hz the error bar and h1..h3 the raw values of the three finest
# levels (coarse -> fine).  FILE with suffix _levels.csv lists all levels,
# the observed order p_obs per mode and the meshes; FILE.log the run log.
#
# Exits 0 with "freefem++ not installed" if FreeFEM is not available.
# EDP=FILE in the environment solves with that script instead of cell.edp
# (gcell_fem.sh: gcell.edp, a general cell).

set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

FF=""
for c in FreeFem++-nw FreeFem++ freefem++; do
  if command -v "$c" >/dev/null 2>&1; then FF="$c"; break; fi
done
if [ -z "$FF" ]; then
  echo "freefem++ not installed"
  exit 0
fi
FFNW=()
[ "$FF" = "FreeFem++" ] && FFNW=(-nw)

# ---------------------------------------------------------------- all cases
if [ "${1:-}" = "all" ]; then
  shift
  R="$HERE/results"
  mkdir -p "$R"
  # lengths in metres, l = 0.01 m, h (half thickness) = 0.0025 m
  run() { local name="$1"; shift; local t0=$SECONDS
          bash "$HERE/run_fem.sh" -o "$R/$name.csv" "$@"
          echo "$name: $((SECONDS - t0)) s" | tee -a "$R/timing.txt"; }
  : > "$R/timing.txt"
  run a_flat_K0.3        -- -K 0.3
  run b_table1_K1        -- -K 1   -d 0.002 -w 0.002
  run c_table2_K1        -- -K 1   -d 0.008 -w 0.005
  run d_fig2a_K0         -- -K 0   -d 0.002 -w 0.002
  run d_fig2a_K0.5       -- -K 0.5 -d 0.002 -w 0.002
  run e_fig2c_K0.5       -- -K 0.5 -d 0.006 -w 0.005
  run f_unequal_K0.5     -- -K 0.5 -dup 0.003 -wup 0.004 -ddown 0.001 -wdown 0.007
  exit 0
fi

# ---------------------------------------------------------------- one case
OUT="$HERE/results/case.csv"
N0=28.2842712474619
RATIO=1.4142135623731
LEVELS=4
NEV=8
FMAX=500e3
PNOM=4
while [ $# -gt 0 ]; do
  case "$1" in
    -o) OUT="$2"; shift 2 ;;
    -n0) N0="$2"; shift 2 ;;
    -ratio) RATIO="$2"; shift 2 ;;
    -levels) LEVELS="$2"; shift 2 ;;
    -nev) NEV="$2"; shift 2 ;;
    -fmax) FMAX="$2"; shift 2 ;;
    -pnom) PNOM="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run_fem.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
CELLARGS=("$@")
[ "$LEVELS" -ge 3 ] || { echo "need >= 3 levels" >&2; exit 2; }
mkdir -p "$(dirname "$OUT")"
BASE="${OUT%.csv}"
LOG="$BASE.log"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

echo "# run_fem.sh $(date -u +%FT%TZ) args: ${CELLARGS[*]}" > "$LOG"
for ((j = 0; j < LEVELS; j++)); do
  n=$(awk -v n0="$N0" -v r="$RATIO" -v j="$j" 'BEGIN{printf "%.6f", n0 * r^j}')
  t0=$SECONDS
  "$FF" "${FFNW[@]}" -v 0 "${EDP:-$HERE/cell.edp}" -n "$n" -nev "$NEV" "${CELLARGS[@]}" \
      > "$TMP/lev$j.txt" 2> "$TMP/lev$j.err" || {
    echo "cell.edp failed at n=$n" >&2; cat "$TMP/lev$j.err" "$TMP/lev$j.txt" >&2; exit 1; }
  mesh=$(grep '^MESH,' "$TMP/lev$j.txt" | tail -1)
  echo "level $((j+1)) n=$n $mesh time=$((SECONDS - t0))s" >> "$LOG"
  grep '^FREQ,' "$TMP/lev$j.txt" | awk -F, -v j="$j" -v n="$n" -v m="$mesh" \
      '{print j "," n "," $2 "," $3 "," m}' >> "$TMP/all.txt"
done

# Richardson extrapolation (awk): three finest levels a (coarse), b, c (fine)
awk -F, -v L="$LEVELS" -v r="$RATIO" -v pnom="$PNOM" -v fmax="$FMAX" \
    -v out="$OUT" -v lev="${BASE}_levels.csv" '
function abs(x) { return x < 0 ? -x : x }
function max(x, y) { return x > y ? x : y }
{ f[$1, $3] = $4; nmode[$1]++; nn[$1] = $2; mesh[$1] = $6 "," $7 "," $8 }
END {
  M = nmode[L - 1]
  for (j = 0; j < L; j++) if (nmode[j] < M) M = nmode[j]
  print "mode,f_Hz,err_Hz,h1_Hz,h2_Hz,h3_Hz" > out
  hdr = "mode"
  for (j = 0; j < L; j++) hdr = hdr ",n" (j + 1) "_Hz"
  print hdr ",p_obs,p_obs_coarse" > lev
  np_ok = 0
  for (m = 1; m <= M; m++) {
    a = f[L - 3, m]; b = f[L - 2, m]; c = f[L - 1, m]
    d1 = b - a; d2 = c - b
    tiny = 1e-11 * max(abs(c), 1)
    p = "nan"
    if (d1 * d2 > 0 && abs(d2) > tiny) p = log(d1 / d2) / log(r)
    pc = "nan"
    if (L >= 4) { e1 = f[L - 3, m] - f[L - 4, m]
      if (e1 * d1 > 0 && abs(d1) > tiny) pc = log(e1 / d1) / log(r) }
    # observed order if sane, otherwise the theoretical one
    pu = (p != "nan" && p >= 2 && p <= 8) ? p : pnom
    fx = c + d2 / (r^pu - 1)
    fnom = c + d2 / (r^pnom - 1)
    # error bar: safety-factor 1.25 on the Richardson correction (GCI),
    # sensitivity to the assumed order, scatter between the two-level
    # extrapolations, round-off floor; if the order could
    # not be observed, the whole last difference.
    err = max(1.25 * abs(d2) / (r^pu - 1), abs(fx - fnom))
    if (pu != p) err = max(err, abs(d2))
    # mesh-to-mesh scatter (unstructured, non-nested meshes): spread of the
    # two-level extrapolations (b,c) and (a,b) at the theoretical order
    err = max(err, abs(fnom - (b + d1 / (r^pnom - 1))))
    err = max(err, 1e-10 * abs(c))
    if (c < fmax) {
      printf "%d,%.6f,%.2e,%.6f,%.6f,%.6f\n", m, fx, err, a, b, c > out
      if (p != "nan") { np_ok++; plist[np_ok] = p }
    }
    line = m
    for (j = 0; j < L; j++) line = line sprintf(",%.8f", f[j, m])
    line = line "," (p == "nan" ? p : sprintf("%.3f", p)) "," (pc == "nan" ? pc : sprintf("%.3f", pc))
    print line > lev
  }
  printf "# levels (n, nv, nt, ndof):" > lev
  for (j = 0; j < L; j++) printf " [%s, %s]", nn[j], mesh[j] > lev
  printf "\n" > lev
  ps = ""
  for (i = 1; i <= np_ok; i++) ps = ps sprintf(" %.2f", plist[i])
  print "observed orders (3 finest levels):" ps
}' "$TMP/all.txt" | tee -a "$LOG"
echo "wrote $OUT" | tee -a "$LOG"
