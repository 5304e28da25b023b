#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Rewrites the Contents list of README.md from its '## ' headings (a
maintenance helper for the docs; not part of the build or the tests)."""
import re, sys
path = sys.argv[1] if len(sys.argv) > 1 else "README.md"
text = open(path, encoding="utf-8").read()
heads = [h for h in re.findall(r"^## (.+)$", text, re.M) if h != "Contents"]
def anchor(h):
    a = h.strip().lower()
    a = re.sub(r"[^\w\- ]", "", a)
    return a.replace(" ", "-")
toc = "\n".join("%d. [%s](#%s)" % (i + 1, h, anchor(h)) for i, h in enumerate(heads))
text = re.sub(r"(## Contents\n)(?:\d+\. .*\n)+", lambda m: m.group(1) + toc + "\n", text, count=1)
open(path, "w", encoding="utf-8").write(text)
