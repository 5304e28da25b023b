#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Rewrites the flag table of README.md from `./shwave --help` (a docs
maintenance helper, not part of the build; the test suite checks that every
flag of --help appears in the README)."""
import re, subprocess, sys
readme = sys.argv[1] if len(sys.argv) > 1 else "README.md"
helptext = subprocess.run(["./shwave", "--help"], capture_output=True, text=True).stdout
rows = []
for line in helptext.splitlines():
    m = re.match(r"^  --(\S+)\s+(\S+)\s+default (\S+)\s+(.*)$", line)
    if not m:
        continue
    name, unit, dflt, rest = m.groups()
    helppart, _, rng = rest.rpartition("; ")
    rng = rng.replace("a number in ", "").replace("an integer in ", "integer in ")
    rows.append("| `--%s` | %s | %s | %s | %s |" % (name, unit.replace("^3", "³"), dflt, rng, helppart.replace("|", "\\|")))
table = "| flag | unit | default | allowed | meaning |\n|---|---|---|---|---|\n" + "\n".join(rows) + "\n"
text = open(readme, encoding="utf-8").read()
text = re.sub(r"\| flag \| unit \| default \| allowed \| meaning \|\n(?:\|.*\n)+", lambda m: table, text, count=1)
open(readme, "w", encoding="utf-8").write(text)
print("%d flags" % len(rows))
