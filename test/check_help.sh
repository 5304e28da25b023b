#!/bin/sh
# SPDX-License-Identifier: MIT
# check_help.sh [--defaults]      (make test runs it plain; make check-readme with --defaults)
#
# Issue 20 item 7: `shwave CMD --help` for every command of `shwave --help`:
#   - no line over 100 columns, two or three examples "  shwave CMD ...";
#   - it lists exactly the flags that the flag table (--help=markdown, the README's) gives CMD,
#     each with the table's default for CMD (its commands column, or "CMD: ... (default X)");
#   - CMD's parser takes them all (`shwave CMD --F1 V1 --F2 V2 ... --no-such-flag` blames only
#     --no-such-flag);
#   - with --defaults: the default shown is the default used: CMD's cheap run (the BASE table
#     below) with "--FLAG DEFAULT" added writes the same bytes (stdout and every file) as without.
# Prints "ok - ..." / "FAIL - ..." lines (test_library.c's lib_script_checks counts them).
exe=${SHWAVE:-./shwave}
case $exe in /*) ;; *) exe=$(pwd)/$exe ;; esac
defaults=0
[ "${1:-}" = "--defaults" ] && defaults=1
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave_help.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM
cmds=$("$exe" --help | sed -n '/^commands:/,/^$/s/^  \([a-z][a-z-]*\) .*/\1/p')
"$exe" --help=markdown > "$tmp/table.md"
[ -n "$cmds" ] && [ -s "$tmp/table.md" ] || { echo "FAIL - help: no commands in shwave --help, or no --help=markdown"; exit 1; }
nbad=0; nflags=0; nex=0; why=""

# compare.awk TABLE HELP (-v c=CMD): for each flag of the flag table, the default it gives CMD (its
# default column if CMD is in its commands column, else the "<br>CMDS: ... (default X)" naming CMD)
# against the help's "  --FLAG UNIT default X" line; prints "bad WHY" lines, then "args ARGS": every
# listed flag with a valid value, for the parser check.
cat > "$tmp/compare.awk" <<'A'
FNR == NR {
  if ($0 !~ /^[|] `--/) next
  split($0, col, " [|] ")
  f = col[1]; sub(/^[|] `--/, "", f); sub(/`$/, "", f)
  order[++nf] = f; sw[f] = col[4] == "switch"
  n = split(col[5], cs, ", "); for (i = 1; i <= n; i++) if (cs[i] == c) want[f] = col[3]
  k = split(col[6], parts, "<br>")
  for (i = 2; i <= k; i++) {
    p = parts[i]; sub(/ [|]$/, "", p); colon = index(p, ": ")
    n = split(substr(p, 1, colon - 1), cs, ", ")
    for (j = 1; j <= n; j++) if (cs[j] == c && match(p, /[(]default [^)]*[)]$/)) want[f] = substr(p, RSTART + 9, RLENGTH - 10)
  }
  next
}
/^  --[A-Za-z0-9-]+ +[^ ]+ +default / { f = $1; sub(/^--/, "", f); if (f in got) dup[f] = 1; got[f] = $4 }
END {
  for (i = 1; i <= nf; i++) {
    f = order[i]
    if ((f in want) != (f in got) || (f in got && got[f] != want[f]) || (f in dup))
      print "bad " c " --help: --" f " " ((f in got) ? "default " got[f] : "not listed") (f in dup ? " (twice)" : "") "; the flag table: " ((f in want) ? want[f] : "not " c "'s")
    if (!(f in got)) continue
    nl++
    d = got[f]
    if (sw[f]) a = a " --" f
    else if (d == "-" || d == "none" || d == "off" || d == "stdout" || d == "N" || d == "fmax/2000") a = a " --" f " 1"
    else a = a " --" f " " d
  }
  print "n " nl
  print "args" a
}
A

for c in $cmds; do
  "$exe" "$c" --help > "$tmp/h.txt" 2>&1 || { nbad=$((nbad + 1)); why="$c --help: exit status"; continue; }
  w=$(awk 'length > 100' "$tmp/h.txt" | wc -l)
  ex=$(grep -c "^  shwave $c " "$tmp/h.txt")
  nex=$((nex + ex))
  [ "$w" -eq 0 ] || { nbad=$((nbad + 1)); why="$c --help: $w lines over 100 columns"; }
  [ "$ex" -ge 2 ] && [ "$ex" -le 3 ] || { nbad=$((nbad + 1)); why="$c --help: $ex examples"; }
  awk -v c="$c" -f "$tmp/compare.awk" "$tmp/table.md" "$tmp/h.txt" > "$tmp/cmp.txt"
  b=$(grep -c '^bad ' "$tmp/cmp.txt")
  [ "$b" -eq 0 ] || { nbad=$((nbad + b)); why=$(sed -n 's/^bad //p' "$tmp/cmp.txt" | head -n 1); }
  nflags=$((nflags + $(sed -n 's/^n //p' "$tmp/cmp.txt")))
  # every listed flag at once: the parser takes them all, and blames only the flag it does not know
  "$exe" "$c" $(sed -n 's/^args//p' "$tmp/cmp.txt") --no-such-flag > /dev/null 2> "$tmp/e.txt"
  grep -q "unknown flag '--no-such-flag'" "$tmp/e.txt" || { nbad=$((nbad + 1)); why="$c does not take all the flags its --help lists: $(head -c 160 "$tmp/e.txt")"; }
done
status=0
if [ $nbad -eq 0 ] && [ $nflags -gt 150 ]; then
  echo "ok - help: shwave CMD --help for $(echo $cmds | wc -w) commands: $nflags flags, each taken by CMD with the flag table's default for CMD, none missing; $nex examples; no line over 100 columns"
else
  echo "FAIL - help: $nbad problems, e.g. $why ($nflags flags listed)"
  status=1
fi

[ $defaults -eq 1 ] || exit $status
# CMD | cheap base arguments | flags to try ("*": every listed flag with a default; FLAG=BASE: that
# flag with its own base, where the default needs another context)
cat > "$tmp/base.txt" <<'B'
roots|--k 0.5|* tol=--k 0.5 --converge nlimit=--k 0.5 --converge --basis paper --tol 1e-3 nedge=--k 0.5 --basis edge
table|--k 1 --nmax 2|* nmax=--k 1
bands|--kpts 3|* kpts= tol=--kpts 3 --converge nedge=--kpts 3 --basis edge
gaps|--kpts 5|* kpts= nedge=--kpts 5 --basis edge tol=--kpts 5 --converge
sweep|--param w --from 0.001 --to 0.003 --steps 3 --kpts 5|* kpts=--param w --from 0.001 --to 0.002 --steps 2 nedge=--param w --from 0.001 --to 0.003 --steps 3 --kpts 5 --basis edge tol=--param w --from 0.001 --to 0.002 --steps 2 --kpts 5 --converge
mode|--band 1 --res 16|* res=--band 1 nedge=--band 1 --res 16 --basis edge
convergence|--band 1 --fmax 300e3|k l band=--fmax 300e3 fmax=
graded|--case 1 --fmin 150e3 --fmax 160e3 --df 10e3 --stop stop.csv|* fmin=--case 1 --fmax 30e3 --df 10e3 fmax=--case 1 --fmin 190e3 --df 10e3 df=--case 1 --fmin 150e3 --fmax 152e3
pulse|--case 1 --f0 150e3 --tmax 2e-4|*
cg|--case 1 --freqs 150e3|N cycles x-source tmax
design|--linear 80e3:0.70,120e3:0.30 --n-stubs 40 --out d.csv|grade delta-c w n-stubs=--linear 80e3:0.70,120e3:0.30 --out d.csv
cbands|--fmin 100e3 --fmax 110e3 --df 5e3|* fmin=--fmax 30e3 --df 5e3 fmax=--fmin 190e3 --df 5e3 df=--fmin 100e3 --fmax 102e3
zak|--bands 2|* bands=
interface|--left "$top/data/cells/dimer.csv" --right "$top/data/cells/dimer_far.csv" --fmin 130e3 --fmax 150e3|N M0 l h mu rho
B
nrun=0; nbad=0; why=""
top=$(pwd)  # the tree's top (make runs this from there): interface's base reads its cell files
while IFS='|' read -r c base tries; do
  "$exe" "$c" --help | sed -n 's/^  --\([A-Za-z0-9-]*\)  *[^ ]*  *default \([^ ]*\) .*/\1 \2/p' > "$tmp/listed.txt"
  list=""
  case " $tries " in *" * "*) list=$(awk '{print $1}' "$tmp/listed.txt") ;; esac
  for x in $tries; do case $x in '*'|*=*) ;; *) list="$list $x" ;; esac; done
  for x in $(printf '%s\n' $tries | sed -n 's/=.*//p'); do list="$list $x"; done
  for f in $(printf '%s\n' $list | sort -u); do
    d=$(awk -v f="$f" '$1 == f { print $2 }' "$tmp/listed.txt")
    case $d in ''|-|none|off|stdout|N|fmax/2000|0.2,...,1.1) continue ;; esac
    b=$base
    own=$(printf '%s\n' "$tries" | sed -n "s/.*\(^\| \)$f=\([^=]*\)\( [a-zA-Z-]*=.*\|\)$/\2/p")
    if printf '%s\n' "$tries" | grep -q "\(^\| \)$f="; then b=$own; fi
    case " $b " in *" --$f "*) continue ;; esac
    # the swept parameter of sweep --param P: P and its per-face flags are refused beside it (exit 2)
    case " $b " in *" --param ${f%-up} "*|*" --param ${f%-down} "*) continue ;; esac
    rm -rf "$tmp/a" "$tmp/b"; mkdir "$tmp/a" "$tmp/b"
    (cd "$tmp/a" && eval "\"$exe\" $c $b --quiet" > stdout.txt 2> /dev/null); ra=$?
    (cd "$tmp/b" && eval "\"$exe\" $c $b --$f $d --quiet" > stdout.txt 2> /dev/null); rb=$?
    nrun=$((nrun + 1))
    if [ $ra -ne 0 ] || [ $rb -ne 0 ] || ! diff -r "$tmp/a" "$tmp/b" > /dev/null; then
      nbad=$((nbad + 1)); why="$why; $c $b: --$f $d changes the output (exit $ra/$rb)"
    fi
  done
done < "$tmp/base.txt"
if [ $nbad -eq 0 ] && [ $nrun -gt 60 ]; then
  echo "ok - help: the default each CMD --help shows is the one it uses: $nrun flags given explicitly at their default change no byte"
else
  echo "FAIL - help defaults: $nbad of $nrun differ$why"
  status=1
fi
exit $status
