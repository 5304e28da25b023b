#!/bin/sh
# SPDX-License-Identifier: MIT
# check_readme.sh -- make check-readme (and CI, test/check_ci.sh): README.md executed (issue 20 item 6).
#
# Every fenced block of README.md is one of:
#   ```sh                     run as one sh -e script, in order, in a scratch copy of the source tree
#                             (tracked files and the built ./shwave): every shell example must run;
#   <!-- output: CMD -->      the block below is CMD's output (run there, after the blocks above it):
#                             compared line by line; a line "..." ends the comparison (abridged);
#   <!-- example: NAME -->    a program that test/examples.sh builds and runs (make test);
#   <!-- needs: MODULE -->    a sh block that runs only where python3 can import MODULE (numpy,
#                             pandas), else is reported as skipped;
#   <!-- not run: REASON -->  shown, not run (a table of timings, make test itself).
# Any other block is a failure. Prints "ok - ..." / "FAIL - ..." / "skip - ..." lines; exit 1 on a failure.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
exe=${SHWAVE:-$here/shwave}
readme=${1:-$here/README.md}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave_readme.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT INT TERM
box=$tmp/tree
mkdir -p "$box"
if git -C "$here" rev-parse --git-dir > /dev/null 2>&1; then
  (cd "$here" && git ls-files -z | xargs -0 cp -p --parents -t "$box" 2> /dev/null)
else
  cp -rp "$here"/. "$box"
fi
cp -p "$exe" "$box/shwave" || { echo "FAIL - readme: no $exe (build it first)"; exit 1; }
[ -x "$box/shwave" ] || { echo "FAIL - readme: $exe is not executable"; exit 1; }

# Split README.md into numbered blocks: $tmp/b.N (the body, fences and their indentation removed),
# $tmp/b.N.kind (sh, output, example, needs, skip, bare), $tmp/b.N.arg (the marker's text), $tmp/b.N.line.
awk -v dir="$tmp" '
  function flush_marker() { mk = ""; ma = "" }
  /^[ ]*<!-- (output|example|needs|not run): .* -->[ ]*$/ {
    s = $0; sub(/^[ ]*<!-- /, "", s); sub(/ -->[ ]*$/, "", s)
    c = index(s, ": "); mk = substr(s, 1, c - 1); ma = substr(s, c + 2); next
  }
  !inb && /^[ ]*```/ {
    n++; inb = 1; ind = match($0, /[^ ]/) - 1; lang = $0; sub(/^[ ]*```/, "", lang)
    kind = mk == "output" ? "output" : mk == "example" ? "example" : mk == "not run" ? "skip" : mk == "needs" ? "needs" : lang == "sh" ? "sh" : "bare"
    print kind > (dir "/b." n ".kind"); print ma > (dir "/b." n ".arg"); print NR > (dir "/b." n ".line")
    printf "" > (dir "/b." n); flush_marker(); next
  }
  inb && /^[ ]*```[ ]*$/ { inb = 0; close(dir "/b." n); next }
  inb { l = $0; if (ind > 0 && substr(l, 1, ind) ~ /^ *$/) l = substr(l, ind + 1); print l > (dir "/b." n); next }
  /[^ ]/ { flush_marker() }
' "$readme"

nok=0; nfail=0; nskip=0; nsh=0; nout=0
i=1
while [ -f "$tmp/b.$i.kind" ]; do
  kind=$(cat "$tmp/b.$i.kind"); arg=$(cat "$tmp/b.$i.arg"); line=$(cat "$tmp/b.$i.line")
  case $kind in
    sh|needs)
      if [ "$kind" = needs ] && ! python3 -c "import $arg" > /dev/null 2>&1; then
        echo "skip - README line $line: needs python3 with $arg"; nskip=$((nskip + 1))
      elif (cd "$box" && sh -e "$tmp/b.$i") > "$tmp/out.txt" 2>&1; then
        nsh=$((nsh + 1))
      else
        echo "FAIL - README line $line: the shell example fails:"; sed 's/^/    /' "$tmp/out.txt" | tail -n 8
        echo "    (the block:)"; sed 's/^/    | /' "$tmp/b.$i" | head -n 12
        nfail=$((nfail + 1))
      fi ;;
    output)
      (cd "$box" && sh -c "$arg") > "$tmp/got.txt" 2>/dev/null
      if awk -v want="$tmp/b.$i" '
          BEGIN { while ((getline w < want) > 0) W[++nw] = w }
          { G[++ng] = $0 }
          END {
            for (k = 1; k <= nw; k++) {
              if (W[k] == "...") exit 0
              if (k > ng || W[k] != G[k]) { printf "line %d: README \"%s\", the command \"%s\"\n", k, W[k], (k > ng ? "(nothing)" : G[k]); exit 1 }
            }
            if (ng != nw) { printf "the command writes %d lines, the README shows %d (end it with ... if abridged)\n", ng, nw; exit 1 }
          }' "$tmp/got.txt" > "$tmp/why.txt"; then
        nout=$((nout + 1))
      else
        echo "FAIL - README line $line: the output shown is not that of '$arg': $(cat "$tmp/why.txt")"; nfail=$((nfail + 1))
      fi ;;
    example) ;;
    skip) nskip=$((nskip + 1)) ;;
    *) echo "FAIL - README line $line: a block that is neither run nor marked (<!-- output/example/needs/not run: ... -->)"
       nfail=$((nfail + 1)) ;;
  esac
  i=$((i + 1))
done
if [ $nfail -eq 0 ] && [ $nsh -gt 0 ]; then
  echo "ok - readme: all $nsh shell examples of README.md run, its $nout outputs shown match the commands' ($nskip blocks shown only or skipped)"
  exit 0
fi
echo "FAIL - readme: $nfail of $((i - 1)) blocks fail ($nsh shell examples ran, $nout outputs matched)"
exit 1
