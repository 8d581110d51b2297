"""A race of Nelder-Mead and COBYLA from the start that stops on a lead that holds,
replayed offline from the runs of ../2026-12-25-race-of-local-searches/.

    python3 experiments/bench/results/2026-12-25-adaptive-race/race_adaptive.py

The two searches run side by side, one evaluation each per step. After step t the leader
is the one with the lower best so far (a tie leads no one). The race ends at the first step
where one search has led for the last k steps, once their paths differ (before that the
race is no race), or when the budget is spent. The leader then goes on along its own path
(its race points replay free, a point both evaluated costs once) until E = budget /
simulations per evaluation evaluations are spent. For each k, and for k a share of E, it
prints the cells (5 files at 100 and 400 simulations) where the race ends at or below the
better search alone, to the 5 digits the tables print, and where it ends at or below
COBYLA alone (the pipeline's lone local search).
"""
import csv, math, os
here = os.path.dirname(os.path.abspath(__file__))
src = os.path.join(here, '..', '2026-12-25-race-of-local-searches', 'best_so_far.csv')
rows = {}
for r in csv.DictReader(open(src)):
    key = (r['file'], int(r['simulations_per_evaluation']))
    rows.setdefault(key, {}).setdefault(r['method'], []).append((r['point'], float(r['best_so_far'])))

def best_after(path, k):  # the best so far after k evaluations (a converged search stays)
    return path[min(k, len(path)) - 1][1] if k > 0 else float('inf')

def five(v):
    return float('%.5g' % v)

def race(nm, co, E, hold):
    """The race's final best, and the step and search it picked."""
    same = next(k for k in range(min(len(nm), len(co))) if nm[k][0] != co[k][0])
    leader, streak = None, 0
    t = 0
    while True:
        t += 1
        spent = len({p for p, _ in nm[:t]} | {p for p, _ in co[:t]})
        if spent >= E:  # the budget ends inside the race: the better of the two
            return min(best_after(nm, t), best_after(co, t)), t, 'budget'
        a, b = best_after(nm, t), best_after(co, t)
        now = 'nm' if a < b else 'co' if b < a else None
        streak = streak + 1 if now is not None and now == leader else (1 if now else 0)
        leader = now
        if t > same and leader and streak >= hold:
            win, lose = (nm, co) if leader == 'nm' else (co, nm)
            spent_by_loser = len({p for p, _ in lose[:t]} - {p for p, _ in win[:t]})
            return best_after(win, E - spent_by_loser), t, leader

cells = []
for (file, spe), paths in sorted(rows.items()):
    nm, co = paths['LN_NELDERMEAD'], paths['LN_COBYLA']
    for budget in (100, 400):
        E = budget // spe
        cells.append((file, budget, E, nm, co))

def report(label, hold_of):
    better, cobyla = [], []
    for file, budget, E, nm, co in cells:
        final, t, pick = race(nm, co, E, hold_of(E))
        alone = min(best_after(nm, E), best_after(co, E))
        if five(final) <= five(alone): better.append(f'{file}@{budget}')
        if five(final) <= five(best_after(co, E)): cobyla.append(f'{file}@{budget}')
    print(f'{label:>14}: at or below the better alone in {len(better):2d} of {len(cells)}, '
          f'at or below COBYLA alone in {len(cobyla):2d}' +
          (f'; misses: ' + ', '.join(sorted({f"{c[0]}@{c[1]}" for c in cells} - set(better))) if len(better) >= len(cells) - 3 else ''))

print('alone: ' + '; '.join(f'{f}@{b} NM {best_after(nm, E):.5g} COBYLA {best_after(co, E):.5g}'
                            for f, b, E, nm, co in cells))
for k in (1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30):
    report(f'k = {k}', lambda E, k=k: k)
for share in (0.05, 0.1, 0.15, 0.2, 0.25, 0.3):
    report(f'k = {share:g} E', lambda E, s=share: max(1, math.ceil(s * E)))
