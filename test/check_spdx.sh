#!/bin/sh
# SPDX-License-Identifier: MIT
# check_spdx.sh (make test): every source file carries "SPDX-License-Identifier: MIT" in its first
# line, or its second after a #! line (issue 20 item 1; LICENSE is the MIT licence).
cd "$(dirname "$0")/.." || exit 2
# git's list where this is the top of a checkout; elsewhere (the private copies that make check-ci
# runs the suite in, under build/) every file of the copy
if [ "$(git rev-parse --show-toplevel 2> /dev/null)" = "$(pwd -P)" ]; then files=$(git ls-files)
else files=$(find -L . -type f ! -path './build/*' ! -path './out/*' | sed 's|^\./||'); fi
n=0; bad=""
for f in $files; do
  case $f in
    *.c|*.h|*.sh|*.py|*.awk|*.edp|*.map|*.1|*.pc.in|*.dict|Makefile|.ci/run|test/hostile_cases.txt) ;;
    *) continue ;;
  esac
  [ -f "$f" ] || continue
  n=$((n + 1))
  if head -n 1 "$f" | grep -q '^#!'; then l=$(sed -n 2p "$f"); else l=$(sed -n 1p "$f"); fi
  case $l in *"SPDX-License-Identifier: MIT"*) ;; *) bad="$bad $f" ;; esac
done
grep -q "^MIT License" LICENSE 2> /dev/null || bad="$bad LICENSE"
if [ -z "$bad" ] && [ $n -gt 40 ]; then echo "ok - licence: LICENSE is MIT and all $n source files carry its SPDX line"
else echo "FAIL - licence: no SPDX-License-Identifier: MIT line (or no MIT LICENSE) in:$bad ($n files)"; exit 1; fi
