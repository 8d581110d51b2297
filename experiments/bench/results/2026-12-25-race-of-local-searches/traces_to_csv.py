"""best_so_far.csv from the runs' evaluations.csv (see README.md).

    python3 traces_to_csv.py OUT_DIR_PREFIX > best_so_far.csv

Reads OUT_DIR_PREFIX<file>_<method>/evaluations.csv for the five files and two methods below
(the folders `syntune tune F_A.json -o out_F_A` wrote) and writes, per evaluation in order,
its point's hash (the parameter columns as written), cost, status and the best exact cost so
far.
"""
import csv, hashlib, sys
FILES = {  # the shipped file: (its run's folder stem, simulations per evaluation)
    'robot2dof/tune_type1.json': ('tune_type1', 4),
    'user_plants/tune_duffing.json': ('tune_duffing', 2),
    'robot2dof/tune_afintsc.json': ('tune_afintsc', 4),
    'robot2dof/tune_ntsmc.json': ('tune_ntsmc', 4),
    'robot2dof/tune_requirements.json': ('tune_requirements', 1),
}
prefix = sys.argv[1]
out = csv.writer(sys.stdout, lineterminator='\n')
out.writerow(['file', 'simulations_per_evaluation', 'method', 'evaluation', 'point', 'cost',
              'status', 'best_so_far'])
for file, (stem, spe) in FILES.items():
    for method in ('LN_NELDERMEAD', 'LN_COBYLA'):
        rows = list(csv.DictReader(open(f'{prefix}{stem}_{method}/evaluations.csv')))
        keys = [k for k in rows[0] if k.startswith(('controller.', 'plant.'))]
        best = float('inf')
        for i, r in enumerate(rows):
            assert int(r['sequence']) == i
            cost = float(r['cost'])
            if r['status'] == 'ok': best = min(best, cost)
            point = hashlib.sha1(','.join(r[k] for k in keys).encode()).hexdigest()[:12]
            out.writerow([file, spe, method, i + 1, point, repr(cost), r['status'], repr(best)])
