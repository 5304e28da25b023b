#!/bin/sh
# SPDX-License-Identifier: MIT
# provenance.sh WHAT -- how a set of recorded figures was made, as "# key: value"
# lines: what, the code (version, results generation, git commit and whether
# the tree had local changes), the compiler and flags of the build ($CC,
# $CFLAGS, as make passes them; defaults cc and the Makefile's), the machine
# (architecture, CPU model, cores, OS) and the date (UTC).  Used by
# test/make_golden.sh (data/PROVENANCE) and test/bench.sh (its first lines).
cd "$(dirname "$0")/.." || exit 2
cc=${CC:-cc}
cflags=${CFLAGS:-$(sed -n 's/^CFLAGS *?= *//p' Makefile)}
version=$(sed -n 's/^#define SHW_VERSION "\(.*\)"/\1/p' shwave.h)
generation=$(sed -n 's/^#define SHW_RESULTS_GENERATION \([0-9]*\).*/\1/p' shwave.h)
commit=$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
if [ "$commit" != unknown ] && ! git diff --quiet HEAD -- shwave.c shwave.h complex_lu.c 2>/dev/null; then
  commit="$commit + local changes to the sources"
fi
ccv=$($cc --version 2>/dev/null | head -n 1)
cpu=$(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo 2>/dev/null | head -n 1)
cores=$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo '?')
echo "# what: ${1:-figures}"
echo "# code: shwave $version, results generation $generation, git $commit"
echo "# compiler: $cc (${ccv:-version unknown})"
echo "# flags: $cflags"
echo "# machine: $(uname -m), ${cpu:-cpu unknown}, $cores cores, $(uname -s) $(uname -r)"
echo "# date: $(date -u +%Y-%m-%dT%H:%MZ)"
