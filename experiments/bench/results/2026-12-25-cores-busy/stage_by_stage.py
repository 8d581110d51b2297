#!/usr/bin/env python3
"""Medians of stage_by_stage.sh's output, per thread count and plots, and the per-pair
speed-ups (round i on 1 thread against round i on 2) of the job, its chains stage and what
is after it; also the idle core-seconds of a 2-thread job, 2 x wall - CPU."""
import collections, statistics, sys
rows = collections.defaultdict(list)
for line in open(sys.argv[1]):
    if line.startswith("#") or not line.strip():
        continue
    t, p, wall, chains, busy, after, cpu = line.split()
    rows[(int(t), p)].append(dict(wall=float(wall), chains=float(chains), busy=float(busy),
                                  after=float(after), cpu=float(cpu)))
med = lambda xs: statistics.median(xs)
for key in sorted(rows):
    r = rows[key]
    print(f"threads {key[0]} {key[1]:8s}", " ".join(f"{k} {med([x[k] for x in r]):.3f}"
          for k in ("wall", "chains", "busy", "after", "cpu")),
          f"busy range {min(x['busy'] for x in r):.0f}-{max(x['busy'] for x in r):.0f} %")
for p in ("no-plot", "plot"):
    one, two = rows[(1, p)], rows[(2, p)]
    for k in ("wall", "chains", "after"):
        ratios = [a[k] / b[k] for a, b in zip(one, two)]
        print(f"{p:8s} {k:6s} speed-up per pair: median {med(ratios):.2f}x "
              f"({min(ratios):.2f}-{max(ratios):.2f}x); ratio of the medians "
              f"{med([a[k] for a in one]) / med([b[k] for b in two]):.2f}x")
    idle = [2 * b["wall"] - b["cpu"] for b in two]
    print(f"{p:8s} idle core-seconds of the 2-thread job: median {med(idle):.2f}")
