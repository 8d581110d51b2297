"""The default pipeline's median against the best single algorithm's, per file and budget.

    python3 experiments/bench/results/cells_against_singles.py PIPELINE.csv... [--singles CSV...]

PIPELINE.csv: syntune_compare_optimisers CSV files with `--methods portfolio` runs. The
singles' medians are the printed tables of 2026-12-17-all-files/README.md (every NLopt
algorithm alone on the seven other shipped tuning files, seeds 1-3; a single algorithm's
code has not changed since); they have 5 significant digits. --singles CSV files give
medians to full precision (a method measured again, or another one); a method's full-
precision median replaces its printed one. A cell counts as at or below the best single
when the pipeline's median is not above it; against a printed median, when the pipeline's
median, rounded as the tables print, is below it. Equal at the printed digits is a tie that
the tables cannot decide: listed and counted apart, never as a win.
Prints one line per cell, the counts, and the geometric mean of pipeline / best single.
"""
import csv, re, statistics, sys, math
singles = {}  # (file, budget) -> (best median, method, to full precision)
cur = None
for line in open('experiments/bench/results/2026-12-17-all-files/README.md'):
    m = re.match(r'\S+ \((experiments/\S+)\): ', line)
    if m: cur = m.group(1); continue
    m = re.match(r'^(G[NL]?_\w+|LN_\w+)\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]', line)
    if m and cur:
        for b, v in zip((100, 400, 1600), m.groups()[1:]):
            v = float(v)
            k = (cur, b)
            if k not in singles or v < singles[k][0]: singles[k] = (v, m.group(1), False)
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
        if 'file' not in r: sys.exit(f'{path}: no "file" column (a CSV of syntune_compare_optimisers)')
        if r['method'] == 'portfolio': continue
        rows.setdefault((r['file'], int(r['budget']), r['method']), []).append(float(r['best_cost']))
    for (f, b, method), v in rows.items():
        if (f, b) not in singles: continue  # the cells of the tables only
        med = statistics.median(v)
        best, best_method, exact = singles[(f, b)]
        if med < best or (method == best_method and not exact): singles[(f, b)] = (med, method, True)
pipe = {}
for path in args:
    rows = {}
    for r in csv.DictReader(open(path)):
        if 'file' not in r: sys.exit(f'{path}: no "file" column (a CSV of syntune_compare_optimisers)')
        if r['method'] != 'portfolio': continue
        rows.setdefault((r['file'], int(r['budget'])), []).append(float(r['best_cost']))
    for k, v in rows.items(): pipe[k] = statistics.median(v)
logs = []; wins = 0; ties = 0; n = 0
for k in sorted(singles):
    if k not in pipe: continue
    best, method, exact = singles[k]; p = pipe[k]; n += 1
    shown = float('%.5g' % p)
    if exact:
        verdict = '<=' if p <= best else f'{100*(p/best-1):.3f} % behind'
    elif shown < best:
        verdict = '<='
    elif shown == best:
        verdict = 'equal to 5 digits: undecided (measure the single again with --singles)'
    else:
        verdict = f'{100*(p/best-1):.2f} % behind'
    wins += verdict == '<='
    ties += verdict.startswith('equal')
    logs.append(math.log(p / best))
    print(f'{k[0]:45s} {k[1]:5d}  pipeline {p:.10g}  best single {best:.10g} ({method})  {verdict}')
if n == 0: sys.exit('no cell of the tables among these files')
print(f'{wins} of {n} cells at or below the best single, {ties} undecided at the printed digits; '
      f'geometric mean of pipeline/best single {math.exp(sum(logs)/len(logs)):.4f}')
