"""A race of Nelder-Mead and COBYLA from the start, replayed offline from their own runs.

    python3 experiments/bench/results/2026-12-25-race-of-local-searches/race_offline.py

best_so_far.csv holds, per file, each local search's evaluations in order (one `syntune
tune` run of the `single` pipeline at 400 simulations; both searches are deterministic and
their path does not depend on the budget, so its first E evaluations are the run at E).
The race: both run r evaluations from the start; a point both evaluate costs once (the
cache); the one with the lower best so far continues its own path (its race points replay
free) until the budget of E = budget / simulations_per_evaluation evaluations is spent.
Prints, per file and budget, each search alone and the race's final best for each r, with the r
for which the race is at or below the better search alone (to 5 digits, as the tables print).
"""
import csv, os
rows = {}
here = os.path.dirname(os.path.abspath(__file__))
for r in csv.DictReader(open(os.path.join(here, 'best_so_far.csv'))):
    key = (r['file'], int(r['simulations_per_evaluation']))
    rows.setdefault(key, {}).setdefault(r['method'], []).append((r['point'], float(r['best_so_far'])))

def ranges(values):  # [3, 4, 5, 9] -> "3-5, 9"
    out = []
    for v in values:
        if out and v == out[-1][1] + 1: out[-1][1] = v
        else: out.append([v, v])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in out) or "none"

def best_after(path, k):  # the best so far after k evaluations (a converged search stays)
    return path[min(k, len(path)) - 1][1] if k > 0 else float('inf')

for (file, spe), paths in rows.items():
    nm, co = paths['LN_NELDERMEAD'], paths['LN_COBYLA']
    for budget in (100, 400):
        E = budget // spe
        alone = min(best_after(nm, E), best_after(co, E))
        cells = []
        for r in range(1, E // 2 + 1):
            win, lose = (nm, co) if best_after(nm, r) <= best_after(co, r) else (co, nm)
            spent_by_loser = len({p for p, _ in lose[:r]} - {p for p, _ in win[:r]})
            final = best_after(win, E - spent_by_loser)
            cells.append((r, final))
        # the first points of the two searches coincide (the start, its first step): until
        # they differ the race ties, and the tie goes to Nelder-Mead, i.e. no race at all
        same = next(k for k in range(len(nm)) if nm[k][0] != co[k][0])
        wins = [r for r, v in cells if float('%.5g' % v) <= float('%.5g' % alone) and r > same]
        print(f"{file} at {budget} simulations ({E} evaluations): Nelder-Mead {best_after(nm, E):.5g}, "
              f"COBYLA {best_after(co, E):.5g}; the race is at or below the better one for "
              f"r = {ranges(wins)} of {same + 1}-{E // 2}")
        step = max(1, len(cells) // 8)
        print("    r -> race: " + "  ".join(f"{r}: {v:.5g}" for r, v in cells[::step]))
