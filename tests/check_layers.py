#!/usr/bin/env python3
"""The layers, read off the includes: no file includes a header of a library above its own.

    core/  <  core/io/  <  plants/  <  plants/experiment/  <  tuner/optimisers/
           <  tuner/tuning/  <  tuner/studies/  <  tuner/distributed/  <  experiments/
           <  tests/

Each library's public headers live in <library folder>/include/syntune/<name>/. A file's
library is the deepest folder of the list above that holds it; a header's library is the
one whose include/ folder holds it. Every `#include "syntune/..."` must name a header of
the tree (a typo or a header left behind by a move fails here too) whose library is not
above the including file's. Run from anywhere: python3 tests/check_layers.py [ROOT];
exit 1 with one line per offending include."""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
LIBRARIES = ["core", "core/io", "plants", "plants/experiment", "tuner/optimisers",
             "tuner/tuning", "tuner/studies", "tuner/distributed", "experiments", "tests"]
RANK = {lib: k for k, lib in enumerate(LIBRARIES)}
SOURCE = re.compile(r"\.(cpp|hpp|h|cc)(\.in)?$")
INCLUDE = re.compile(r'\s*#\s*include\s*[<"](syntune/[^">]+)[">]')


def library_of(rel):
    best = None
    for lib in LIBRARIES:
        if rel == lib or rel.startswith(lib + "/"):
            if best is None or len(lib) > len(best):
                best = lib
    return best


sources, headers = [], {}
for top in ("core", "plants", "tuner", "experiments", "tests"):
    for folder, dirs, names in os.walk(os.path.join(ROOT, top)):
        dirs[:] = [d for d in dirs if not d.startswith(".") and d != "build"]
        for name in names:
            rel = os.path.relpath(os.path.join(folder, name), ROOT)
            if not SOURCE.search(name):
                continue
            sources.append(rel)
            m = re.search(r"^(.*)/include/(syntune/.+)$", rel)
            if m:
                if m.group(2) in headers:
                    print(f"{rel}: header {m.group(2)} also in {headers[m.group(2)]}")
                headers[m.group(2)] = m.group(1)

problems = []
for rel in sorted(sources):
    own = library_of(rel)
    if own is None:
        problems.append(f"{rel}: in no library folder of {LIBRARIES}")
        continue
    with open(os.path.join(ROOT, rel), encoding="utf-8", errors="replace") as f:
        for n, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if target not in headers:
                problems.append(f"{rel}:{n}: includes {target}, which no include/ folder holds")
                continue
            home = library_of(headers[target])
            if RANK[home] > RANK[own]:
                problems.append(f"{rel}:{n}: includes {target} of {home}/, a layer above {own}/")

for p in problems:
    print(p)
print(f"check_layers: {len(sources)} files, {len(headers)} public headers: " +
      (f"{len(problems)} problem(s)" if problems else "every include points down or sideways"))
sys.exit(1 if problems else 0)
