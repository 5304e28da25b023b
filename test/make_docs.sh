#!/bin/sh
# SPDX-License-Identifier: MIT
# make docs: rewrites the generated parts of the documentation from the program's flag table
# (issue 20 item 7): the README's flag table (after its "<!-- generated: ./shwave --help=markdown"
# line, up to the next blank line) and shwave.1's OPTIONS entries (between '.\" flags begin' and
# '.\" flags end'). make test fails while they differ (test_cli_help).
set -eu
exe=${SHWAVE:-./shwave}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/shwave_docs.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
"$exe" --help=markdown > "$tmp/table.md"
"$exe" --help=man > "$tmp/options.man"
awk -v gen="$tmp/table.md" '
  skip && /^$/ { skip = 0 }
  skip { next }
  { print }
  /^<!-- generated: \.\/shwave --help=markdown/ { while ((getline l < gen) > 0) print l; skip = 1 }
' README.md > "$tmp/README.md"
awk -v gen="$tmp/options.man" '
  /^\.\\" flags end/ { skip = 0 }
  skip { next }
  { print }
  /^\.\\" flags begin/ { while ((getline l < gen) > 0) print l; skip = 1 }
' shwave.1 > "$tmp/shwave.1"
for f in README.md shwave.1; do
  if cmp -s "$f" "$tmp/$f"; then echo "make docs: $f up to date"; else cp "$tmp/$f" "$f"; echo "make docs: $f rewritten"; fi
done
