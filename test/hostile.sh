#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# hostile.sh SHWAVE [CASES]      (run by the test runner: make test, make check-sanitize)
#
# The hostile-input set of issue 14: every line of CASES (default
# test/hostile_cases.txt) is one command line and the promise it must keep:
#
#   EXIT NEEDLE | ARGS
#
# ARGS is evaluated by bash after SHWAVE (so quotes, '' and redirections such
# as >&- or >/dev/full work) in a fixture directory (stub and overlay files
# good and bad, an existing output, directories, a symbolic link: see
# make_fixtures below), made afresh whenever a case changed it.  The promise checked:
#   - the exit status is EXIT;
#   - EXIT != 0: stderr is exactly one line and contains NEEDLE (a flag,
#     usually), stdout is empty, and no file of the fixture directory was
#     created, removed or changed (names, types, sizes and modification
#     times compared);
#   - EXIT = 0: stdout and every file created or changed hold no NaN or Inf
#     (NEEDLE, if not '-', must then appear in stdout or in a new file);
#   - always: no sanitizer report on stderr, and done within HOSTILE_TIMEOUT s.
# Prints one line per broken case ("BROKEN: line N: ...: why") and the summary
# "hostile: N cases, M broken"; exit status 1 if any broke.
# HOSTILE_FILTER=REGEX runs only the cases whose ARGS match it, HOSTILE_SKIP=REGEX
# all but those (test/check_ports.sh: the POSIX-only cases under wine); HOSTILE_EVERY=K
# (make test: a fast subset) runs every K-th case, and every case of the
# sections whose header line ("# ---- ...") says "(always)".
set -u
if [ $# -lt 1 ]; then
  echo "usage: $0 SHWAVE [CASES]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
case $1 in
  /*) S=$1 ;;
  *) S=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") ;;
esac
cases=${2:-$here/hostile_cases.txt}
case $cases in /*) ;; *) cases=$(pwd)/$cases ;; esac
[ -x "$S" ] || { echo "hostile: $S is not executable" >&2; exit 2; }
[ -r "$cases" ] || { echo "hostile: cannot read $cases" >&2; exit 2; }
base=$(mktemp -d "${TMPDIR:-/tmp}/shwave-hostile.XXXXXX") || exit 2
trap 'rm -rf "$base"' EXIT

hdr="x_center_m,d_up_m,w_up_m,d_down_m,w_down_m"
make_fixtures() {  # the files every case sees, in directory $1
  local d=$1
  mkdir -p "$d/DIR/sub" "$d/EMPTY"
  echo keep > "$d/DIR/sub/file"
  printf 'precious\n' > "$d/exist.csv"
  printf 'precious svg\n' > "$d/exist.svg"
  ln -s exist.csv "$d/link.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005\n0.03,0.001,0.004,0,0\n' "$hdr" > "$d/good.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005\n' "$hdr" > "$d/one.csv"
  printf '%s\n' "$hdr" > "$d/nostubs.csv"
  : > "$d/empty.csv"
  printf 'x,y\n0.01,0.002,0.005,0.002,0.005\n' > "$d/badheader.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005\n0.03,0.001\0,junk,0,0\n' "$hdr" > "$d/nul.csv"
  printf '%s\n0.01,nan,0.005,0.002,0.005\n' "$hdr" > "$d/nan.csv"
  printf '%s\n0.01,0.002,inf,0.002,0.005\n' "$hdr" > "$d/inf.csv"
  printf '%s\n0.01,0.002,1e308,0.002,0.005\n' "$hdr" > "$d/wide308.csv"
  printf '%s\n0.01,0.002,1e6,0.002,0.005\n' "$hdr" > "$d/wide1e6.csv"
  printf '%s\n1e300,0.002,0.005,0.002,0.005\n' "$hdr" > "$d/far300.csv"
  printf '%s\n1e16,0.002,0.005,0.002,0.005\n1e16,0.002,0.005,0.002,0.005\n' "$hdr" > "$d/far16.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005\n0.013,0.002,0.005,0,0\n' "$hdr" > "$d/overlap.csv"
  printf '%s\n0.01,0.002,0.005,0.002\n' "$hdr" > "$d/short.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005,7\n' "$hdr" > "$d/long.csv"
  printf '%s\n0.01,-0.002,0.005,0.002,0.005\n' "$hdr" > "$d/negative.csv"
  printf '%s\n0.01,0.002,1e-9,0.002,0.005\n' "$hdr" > "$d/thin.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005 x\n' "$hdr" > "$d/trailing.csv"
  printf '%s\n0.01,1,0.005,0,0\n' "$hdr" > "$d/tall.csv"
  printf '%s\n0.01,0.002,0.005,0.002,0.005\n999,0.002,0.005,0.002,0.005\n' "$hdr" > "$d/farstub.csv"
  awk -v h="$hdr" 'BEGIN { print h; for (i = 0; i < 100000; i++) printf "%.6f,0.002,0.005,0.002,0.005\n", 0.01 * (i + 0.5) }' > "$d/s100k.csv"
  { printf '%s\n0.01,' "$hdr"; head -c 2000 /dev/zero | tr '\0' '1'; printf ',0.005,0,0\n'; } > "$d/longline.csv"
  printf '\x7fELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0>\0' > "$d/binary.csv"
  printf 'k,f_Hz\n0.5,150000\n1,200000\n' > "$d/overlay.csv"
  printf 'k,f_Hz\n0.5,nan\n' > "$d/overlay_nan.csv"
  printf 'k,f_Hz\n0.5;150000\n' > "$d/overlay_semi.csv"
  printf 'k,f_Hz\n0.5,15\0000\n' > "$d/overlay_nul.csv"
  { printf 'k,f_Hz\n0.5,'; head -c 1500 /dev/zero | tr '\0' '1'; printf '\n'; } > "$d/overlay_long.csv"
  printf 'k,f_Hz\n1e300,1\n' > "$d/overlay_far.csv"
  # issue 24: hexadecimal and underflowing numbers in files, a FIFO, a dangling link, an input named like a VTK output
  printf '%s\n0x1p-7,0.002,0.005,0.002,0.005\n' "$hdr" > "$d/hex.csv"
  printf '%s\n0.01,1e-400,0.005,0.002,0.005\n' "$hdr" > "$d/under.csv"
  printf 'k,f_Hz\n0x1p-1,150000\n' > "$d/overlay_hex.csv"
  printf 'f_Hz,x_stop_m\n80e3,0.7\n0x1d4c0,0.3\n' > "$d/target_hex.csv"
  printf 'f_Hz,x_stop_m\n80e3,0.7\n120e3,1e-400\n' > "$d/target_under.csv"
  command -v mkfifo > /dev/null 2>&1 && mkfifo "$d/fifo.csv"
  ln -s missing.csv "$d/dangling.csv"
  cp "$d/good.csv" "$d/p_001.vtk"
  # issue 19: cell files (--cell), good and bad
  local ch="face,x_center_m,width_m,height_m" cm="face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3"
  printf '%s\nup,-0.0025,0.002,0.002\ndown,0.0025,0.002,0.002\n' "$ch" > "$d/cell.csv"
  printf '%s\nup,0,0.004,0.004,1.59e9,1180\ndown,0,0.004,0.004,,\n' "$cm" > "$d/cell_soft.csv"
  printf 'face,x,w,d\nup,0,0.002,0.002\n' > "$d/cell_badheader.csv"
  printf '%s\nup,0,nan,0.002\n' "$ch" > "$d/cell_nan.csv"
  printf '%s\nup,0,0.002,inf\n' "$ch" > "$d/cell_inf.csv"
  printf '%s\nup,0,-0.002,0.002\n' "$ch" > "$d/cell_negative.csv"
  printf '%s\nup,-0.001,0.002,0.002\nup,0.001,0.002,0.002\n' "$ch" > "$d/cell_touch.csv"
  printf '%s\nup,0,0.004,0.002\nup,0.003,0.002,0.002\n' "$ch" > "$d/cell_overlap.csv"
  printf '%s\nup,-0.0045,0.001,0.002\nup,0.0045,0.001,0.002\n' "$ch" > "$d/cell_across.csv"
  printf '%s\nup,0.0045,0.002,0.002\n' "$ch" > "$d/cell_cross.csv"
  printf '%s\nup,1e300,0.002,0.002\n' "$ch" > "$d/cell_far.csv"
  printf '%s\nup,0,0.002,1e308\n' "$ch" > "$d/cell_tall.csv"
  printf '%s\nup,0x1p-9,0.002,0.002\n' "$ch" > "$d/cell_hex.csv"
  printf '%s\nup,0,1e-400,0.002\n' "$ch" > "$d/cell_under.csv"
  printf '%s\nside,0,0.002,0.002\n' "$ch" > "$d/cell_face.csv"
  printf '%s\nup,0,0.002\n' "$ch" > "$d/cell_short.csv"
  printf '%s\nup,0,0.002,0.002,7\n' "$ch" > "$d/cell_long.csv"
  printf '%s\nup,0,0.002\0,0.002\n' "$ch" > "$d/cell_nul.csv"
  printf '%s\nup,0,0.002,0.002,1e308,1000\n' "$cm" > "$d/cell_muhuge.csv"
  printf '%s\nup,0,0.002,0.002,nan,1000\n' "$cm" > "$d/cell_munan.csv"
  printf '%s\nup,0,0.002,0.002,1e9,-5\n' "$cm" > "$d/cell_rhoneg.csv"
  printf '%s\nup,0,0.002,0.002,1e9,\n' "$cm" > "$d/cell_halfmat.csv"
  awk -v h="$ch" 'BEGIN { print h; for (i = 0; i < 65; i++) printf "up,%.6f,0.00005,0.001\n", -0.0048 + i * 0.00015 }' > "$d/cell_65.csv"  # one more than SHW_GCELL_MAXSTUBS
  awk -v h="$ch" 'BEGIN { print h; for (i = 0; i < 100000; i++) printf "up,0,0.0001,0.001\n" }' > "$d/cell_100k.csv"
  { printf '%s\nup,0,0.002,' "$ch"; head -c 2000 /dev/zero | tr '\0' '1'; printf '\n'; } > "$d/cell_longline.csv"
}
snapshot() {  # one line per entry under $1: name, type, size and modification time (not of directories)
  find "$1" -mindepth 1 \( -type d -printf '%P d\n' \) -o \( -type l -printf '%P l %l\n' \) -o -printf '%P %y %s %T@\n'
}
has_nonfinite() {  # a NaN or Inf in any of the files given
  grep -Eiqs '(^|[^a-z_])[-+]?(nan|inf(inity)?)([^a-z_]|$)' "$@"
}

tmo=""  # a case running longer than HOSTILE_TIMEOUT seconds (60) is broken (exit 124)
command -v timeout > /dev/null 2>&1 && tmo="timeout -k 5 ${HOSTILE_TIMEOUT:-60}"
w=$base/w
make_fixtures "$w"
before=$(snapshot "$w")
n=0 broken=0 ln=0 k=0 always=0
while IFS= read -r line || [ -n "$line" ]; do
  ln=$((ln + 1))
  case $line in
    '# ----'*'(always)'*) always=1; continue ;;
    '# ----'*) always=0; continue ;;
    '' | '#'*) continue ;;
  esac
  k=$((k + 1))
  if [ "${HOSTILE_EVERY:-1}" -gt 1 ] && [ "$always" = 0 ] && [ $((k % HOSTILE_EVERY)) -ne 0 ]; then continue; fi
  spec=${line%% | *}
  args=${line#* | }
  if [ "$spec" = "$line" ]; then echo "BROKEN: line $ln: no ' | ' separator: $line"; broken=$((broken + 1)); continue; fi
  want=${spec%% *}
  needle=${spec#* }
  [ "$needle" = "$spec" ] && needle=-
  if [ -n "${HOSTILE_FILTER:-}" ] && ! [[ $args =~ $HOSTILE_FILTER ]]; then continue; fi
  if [ -n "${HOSTILE_SKIP:-}" ] && [[ $args =~ $HOSTILE_SKIP ]]; then continue; fi
  n=$((n + 1))
  cd "$w" || exit 2
  eval "$tmo \"\$S\" $args" > "$base/out" 2> "$base/err" < /dev/null
  rc=$?
  cd "$base" || exit 2
  after=$(snapshot "$w")
  err=$(< "$base/err")
  why=""
  [ "$rc" = "$want" ] || why="$why; exit $rc, want $want"
  case $err in *Sanitizer* | *"runtime error"*) why="$why; sanitizer report" ;; esac
  if [ "$want" != 0 ]; then
    nls=${err//[!$'\n']/}
    nl=$(( ${#err} ? ${#nls} + 1 : 0 ))
    [ "$nl" -eq 1 ] || why="$why; $nl lines on stderr"
    case $needle in -) ;; *) case $err in *"$needle"*) ;; *) why="$why; stderr does not name '$needle'" ;; esac ;; esac
    [ ! -s "$base/out" ] || why="$why; stdout not empty"
    [ "$after" = "$before" ] ||
      why="$why; files changed: $(diff <(printf '%s\n' "$before") <(printf '%s\n' "$after") | grep '^[<>]' | head -n 3 | tr '\n' ' ')"
  else
    new=()  # the files created or changed
    while IFS= read -r f; do
      f=${f% *}; f=${f% *}; f=${f% *}
      [ -f "$w/$f" ] && new+=("$w/$f")
    done < <(comm -13 <(printf '%s\n' "$before" | sort) <(printf '%s\n' "$after" | sort) | grep -v ' [dl]\( \|$\)')
    if has_nonfinite "$base/out" "${new[@]}"; then why="$why; NaN or Inf in the output"; fi
    if [ "$needle" != - ] && ! grep -qsF -- "$needle" "$base/out" "${new[@]}"; then why="$why; '$needle' not in the output"; fi
  fi
  if [ "$after" != "$before" ]; then  # back to the fixtures for the next case
    rm -rf "$w"
    make_fixtures "$w"
    before=$(snapshot "$w")
  fi
  if [ -n "$why" ]; then
    broken=$((broken + 1))
    echo "BROKEN: line $ln: $args: ${why#; } (stderr: $(printf '%s' "${err:0:300}" | tr '\n' '|'))"
  fi
done < "$cases"
echo "hostile: $n cases, $broken broken"
[ "$broken" -eq 0 ]
