"""The default pipeline's median against the best single algorithm's, per file and budget.

    python3 experiments/bench/results/cells_against_singles.py PIPELINE.csv... [--singles CSV...]

PIPELINE.csv: syntune_compare_optimisers CSV files with `--methods portfolio` runs. The
singles' medians are the printed tables of 2026-12-17-all-files/README.md (every NLopt
algorithm alone on the seven other shipped tuning files, seeds 1-3; a single algorithm's
code has not changed since); they have 5 significant digits. --singles CSV files give
medians to full precision (a method measured again, or another one); a method's full-
precision median replaces its printed one, and the runs of one cell and method are pooled
over the files given. A cell counts as at or below the best single when the pipeline's
median is at or below every single's: not above a full-precision median, and, rounded as
the tables print, below a printed one. Equal to a printed one at its digits (and below the
rest) is a tie the tables cannot decide: listed and counted apart, never as a win.
Prints one line per cell, the counts, and the geometric mean of pipeline / best single.
"""
import csv, re, statistics, sys, math
# (file, budget) -> {method: (median, to full precision)}: every single, so that a tie at
# the printed digits is never decided by one method's full-precision median alone
singles = {}
cur = None
for line in open('experiments/bench/results/2026-12-17-all-files/README.md'):
    m = re.match(r'\S+ \((experiments/\S+)\): ', line)
    if m: cur = m.group(1); continue
    m = re.match(r'^(G[NL]?_\w+|LN_\w+)\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]\s+(\S+?)\*?\s+\[\S+\]', line)
    if m and cur:
        for b, v in zip((100, 400, 1600), m.groups()[1:]):
            singles.setdefault((cur, b), {})[m.group(1)] = (float(v), False)
# --singles CSV...: further single methods measured on the tables' cells (every method in
# those files but the portfolio), e.g. an outside optimiser, or a method measured again
args = sys.argv[1:]
extra = []
if '--singles' in args:
    k = args.index('--singles')
    extra = args[k + 1:]
    args = args[:k]
def runs_of(paths, portfolio):
    """(file, budget, method) -> best costs of every run, pooled over the files."""
    rows = {}
    for path in paths:
        for r in csv.DictReader(open(path)):
            if 'file' not in r: sys.exit(f'{path}: no "file" column (a CSV of syntune_compare_optimisers)')
            if (r['method'] == 'portfolio') != portfolio: continue
            rows.setdefault((r['file'], int(r['budget']), r['method']), []).append(float(r['best_cost']))
    return rows
for (f, b, method), v in runs_of(extra, False).items():
    if (f, b) not in singles: continue  # the cells of the tables only
    singles[(f, b)][method] = (statistics.median(v), True)
pipe = {(f, b): statistics.median(v) for (f, b, _), v in runs_of(args, True).items()}
def against(p, value, exact):
    """'win', 'tie' (equal at the printed digits) or 'loss' of the pipeline's p."""
    if exact: return 'win' if p <= value else 'loss'
    shown = float('%.5g' % p)
    return 'win' if shown < value else 'tie' if shown == value else 'loss'
logs = []; wins = 0; ties = 0; n = 0
for k in sorted(singles):
    if k not in pipe: continue
    methods = singles[k]; p = pipe[k]; n += 1
    method, (best, exact) = min(methods.items(), key=lambda kv: kv[1][0])
    outcomes = {m: against(p, v, e) for m, (v, e) in methods.items()}
    lost = [m for m, o in outcomes.items() if o == 'loss']
    tied = [m for m, o in outcomes.items() if o == 'tie']
    if lost:
        worst = min(lost, key=lambda m: methods[m][0])
        verdict = f'{100*(p/methods[worst][0]-1):.3f} % behind {worst}'
    elif tied:
        verdict = 'equal to 5 digits to ' + ', '.join(tied) + ': undecided (measure again with --singles)'
    else:
        verdict = '<='
    wins += verdict == '<='
    ties += verdict.startswith('equal')
    logs.append(math.log(p / best))
    print(f'{k[0]:45s} {k[1]:5d}  pipeline {p:.10g}  best single {best:.10g} ({method})  {verdict}')
if n == 0: sys.exit('no cell of the tables among these files')
print(f'{wins} of {n} cells at or below the best single, {ties} undecided at the printed digits; '
      f'geometric mean of pipeline/best single {math.exp(sum(logs)/len(logs)):.4f}')
