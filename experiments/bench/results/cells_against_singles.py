"""The default pipeline's median against the best single algorithm's, per file and budget.

    python3 experiments/bench/results/cells_against_singles.py PIPELINE.csv... [--singles CSV...]

PIPELINE.csv: syntune_compare_optimisers CSV files with `--methods portfolio` runs. The
singles' medians are the printed tables of 2026-12-17-all-files/README.md (every NLopt
algorithm alone on the seven other shipped tuning files, seeds 1-3; a single algorithm's
code has not changed since). A cell counts as at or below the best single when the
pipeline's median, rounded as the tables print (5 significant digits), is not above it.
Prints one line per cell, the count, and the geometric mean of pipeline / best single.
"""
import csv, re, statistics, sys, math
singles = {}  # (file stem, budget) -> (best median, method)
cur = None
for line in open('experiments/bench/results/2026-12-17-all-files/README.md'):
    m = re.match(r'\S+ \((experiments/\S+)\): ', line)
    if m: cur = m.group(1); continue
    m = re.match(r'^(G[NL]?_\w+|LN_\w+)\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]', line)
    if m and cur:
        for b, v in zip((100, 400, 1600), m.groups()[1:]):
            v = float(v)
            k = (cur, b)
            if k not in singles or v < singles[k][0]: singles[k] = (v, m.group(1))
# --singles CSV...: further single methods measured on the tables' cells (every method in
# those files but the portfolio), e.g. an outside optimiser
args = sys.argv[1:]
extra = []
if '--singles' in args:
    k = args.index('--singles')
    extra = args[k + 1:]
    args = args[:k]
for path in extra:
    rows = {}
    for r in csv.DictReader(open(path)):
        if r['method'] == 'portfolio': continue
        rows.setdefault((r['file'], int(r['budget']), r['method']), []).append(float(r['best_cost']))
    for (f, b, method), v in rows.items():
        if (f, b) not in singles: continue  # the cells of the tables only
        med = float('%.5g' % statistics.median(v))  # as the tables print
        if med < singles[(f, b)][0]: singles[(f, b)] = (med, method)
pipe = {}
for path in args:
    rows = {}
    for r in csv.DictReader(open(path)):
        if r['method'] != 'portfolio': continue
        rows.setdefault((r['file'], int(r['budget'])), []).append(float(r['best_cost']))
    for k, v in rows.items(): pipe[k] = statistics.median(v)
logs = []; wins = 0; n = 0
for k in sorted(singles):
    if k not in pipe: continue
    best, method = singles[k]; p = pipe[k]; n += 1
    # the printed singles have 5 significant digits: equal within that rounding
    eq = float('%.5g' % p) <= best
    wins += eq
    logs.append(math.log(p / best))
    print(f'{k[0]:45s} {k[1]:5d}  pipeline {p:.6g}  best single {best:.6g} ({method})  {"<=" if eq else f"{100*(p/best-1):.2f} % behind"}')
print(f'{wins} of {n} cells at or below the best single; geometric mean of pipeline/best single {math.exp(sum(logs)/len(logs)):.4f}')
