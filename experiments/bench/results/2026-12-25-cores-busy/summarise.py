#!/usr/bin/env python3
"""Medians of cli_after_chains_raw.txt: per thread count and plots, the wall time, the
chains stage's wall time (the summary's "threads busy" line), what is left (the process's
start, the warm start and the report stage) and the CPU time (user + system, gnuplot
included); the speed-ups are per pair (run i on 1 thread against run i on 2)."""
import statistics, sys, collections
rows = collections.defaultdict(list)
for line in open(sys.argv[1] if len(sys.argv) > 1 else "cli_after_chains_raw.txt"):
    if line.startswith("#"):
        continue
    f = line.split()
    rows[(f[0], f[1])].append({k: float(f[i + 1]) for i, k in enumerate(f) if k in ("wall", "chains", "after", "cpu")})
for key in sorted(rows):
    r = rows[key]
    print(key[0], key[1], " ".join(f"{k} {statistics.median(x[k] for x in r):.3f}" for k in ("wall", "chains", "after", "cpu")))
for p in ("P=plot", "P=--no-plot"):
    one, two = rows[("T=1", p)], rows[("T=2", p)]
    for k in ("wall", "chains", "after"):
        print(p, k, "speed-up per-pair median", f"{statistics.median(a[k] / b[k] for a, b in zip(one, two)):.2f}x")
