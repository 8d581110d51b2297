#!/usr/bin/env bash
# `syntune tune --backend mpi` under mpirun against the same job on one machine (ctest
# test mpi_tune, built with -DSYNTUNE_MPI=ON):
#   1. mpirun -np 3: gains.json and evaluations.csv bit for bit those of the local run;
#   2. a job stopped at its time limit with 3 ranks, resumed with 2: the local run's gains;
#   3. bad input: exit 2 from mpirun, every rank ended (no hang);
#   4. compare (smoke) and reproduce --retune (smoke): one job after another over the same
#      workers, each tuning run's gains.json and the tables those of the local run;
#   5. SIGUSR1 to mpirun (which forwards it to every rank): exit 4, the best so far written;
#   6. a job of 4 scenarios, whose (candidate, scenario) pairs are the work items, with and
#      without pruning (scenarios one after another, or all at once): the local results;
#   7. a warm start (its log-scaled values exact on every rank): the local results;
#   8. a Pareto job (NSGA-II, its vector evaluations carried as residuals): pareto.csv,
#      evaluations.csv and the gains files bit for bit those of the local run, also when
#      stopped at its time limit with 3 ranks and resumed with 2; a comparison of fronts
#      (smoke): every run's pareto.csv and the tables those of the local run; a time limit
#      that fires while the workers' first simulations (about 5 s each) run cancels them:
#      no evaluation completes.
#
#   mpi_tune.sh SYNTUNE SOURCE_DIR WORK_DIR
set -euo pipefail
bin=$1
source=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
mpi=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
fail() {
  echo "mpi_tune.sh: FAILED: $*" >&2
  exit 1
}
same() {  # same FILE in two folders, byte for byte
  cmp "$2/$1" "$3/$1" || fail "$1 differs between $2 and $3"
}

"$bin" tune --default --no-plot -o "$work/local" >"$work/local.log" 2>&1 || fail "local run"
"${mpi[@]}" -np 3 "$bin" tune --default --no-plot --backend mpi -o "$work/mpi3" \
  >"$work/mpi3.log" 2>&1 || { cat "$work/mpi3.log"; fail "mpirun -np 3"; }
grep -q "2 worker rank(s)" "$work/mpi3.log" || fail "rank 0 did not see 2 workers"
same gains.json "$work/local" "$work/mpi3"
same evaluations.csv "$work/local" "$work/mpi3"
echo "mpi_tune.sh: -np 3 gives the local run's gains.json and evaluations.csv"

set +e
"${mpi[@]}" -np 3 "$bin" tune --default --no-plot --backend mpi --time 0.5 -o "$work/cut" \
  >"$work/cut.log" 2>&1
status=$?
set -e
[ "$status" = 5 ] || { cat "$work/cut.log"; fail "a job with --time 0.5 exited $status, not 5"; }
[ -f "$work/cut/checkpoint.json" ] || fail "no checkpoint after the time limit"
"${mpi[@]}" -np 2 "$bin" tune --default --no-plot --backend mpi --resume "$work/cut" \
  -o "$work/resumed" >"$work/resumed.log" 2>&1 || { cat "$work/resumed.log"; fail "resume, -np 2"; }
same gains.json "$work/local" "$work/resumed"
echo "mpi_tune.sh: stopped with 3 ranks, resumed with 2: the local run's gains.json"

set +e
timeout 120 "${mpi[@]}" -np 3 "$bin" tune "$work/missing.json" --backend mpi -o "$work/bad" \
  >"$work/bad.log" 2>&1
status=$?
set -e
[ "$status" = 2 ] || { cat "$work/bad.log"; fail "bad input exited $status, not 2"; }
grep -q "missing.json" "$work/bad.log" || fail "the message does not name the file"
echo "mpi_tune.sh: bad input exits 2 and ends every rank"

compare=$source/experiments/compare/arm_mu_variants.json
"$bin" compare "$compare" --smoke --no-plot -o "$work/compare_local" >"$work/cl.log" 2>&1 ||
  fail "local compare"
"${mpi[@]}" -np 3 "$bin" compare "$compare" --smoke --no-plot --backend mpi \
  -o "$work/compare_mpi" >"$work/cm.log" 2>&1 || { cat "$work/cm.log"; fail "compare, -np 3"; }
same runs.csv "$work/compare_local" "$work/compare_mpi"
jobs=0
for f in $(cd "$work/compare_local" && find runs -name gains.json | sort); do
  same "$f" "$work/compare_local" "$work/compare_mpi"
  jobs=$((jobs + 1))
done
[ "$jobs" -ge 2 ] || fail "compare ran $jobs tuning jobs"
"$bin" reproduce hyd_table7 --dir "$source/experiments/paper" --retune --smoke --no-plot \
  -o "$work/reproduce_local" >"$work/rl.log" 2>&1 || fail "local reproduce --retune"
"${mpi[@]}" -np 3 "$bin" reproduce hyd_table7 --dir "$source/experiments/paper" --retune \
  --smoke --no-plot --backend mpi -o "$work/reproduce_mpi" >"$work/rm.log" 2>&1 ||
  { cat "$work/rm.log"; fail "reproduce --retune, -np 3"; }
same claims.csv "$work/reproduce_local" "$work/reproduce_mpi"
for f in $(cd "$work/reproduce_local" && find retune -name gains.json | sort); do
  same "$f" "$work/reproduce_local" "$work/reproduce_mpi"
done
echo "mpi_tune.sh: compare ($jobs tuning runs) and reproduce --retune over MPI: the local results"

"${mpi[@]}" -np 3 "$bin" tune --default --no-plot --backend mpi --budget 100000 \
  -o "$work/signalled" >"$work/signalled.log" 2>&1 &
runner=$!
for _ in $(seq 1 200); do  # until the job has evaluated (its first checkpoint), at most 20 s
  [ -f "$work/signalled/checkpoint.json" ] && break
  sleep 0.1
done
sleep 1
kill -USR1 "$runner"
set +e
wait "$runner"
status=$?
set -e
[ "$status" = 4 ] || { cat "$work/signalled.log"; fail "SIGUSR1 to mpirun: exit $status, not 4"; }
[ -f "$work/signalled/gains.json" ] || fail "no gains.json after SIGUSR1"
grep -q '"outcome": "interrupted"' "$work/signalled/summary.json" || fail "summary not interrupted"
echo "mpi_tune.sh: SIGUSR1 to mpirun: exit 4 with the best so far"

tuning=$source/experiments/robot2dof/tune_afintsc.json
jq --arg dir "$source/experiments/robot2dof/" '.experiment = $dir + .experiment
  | .optimiser.pruning = true' "$tuning" >"$work/pruned.json"
for job in "$tuning" "$work/pruned.json"; do
  name=$(basename "$job" .json)
  "$bin" tune "$job" --budget 120 --no-plot -o "$work/local_$name" >"$work/l_$name.log" 2>&1 ||
    fail "local $name"
  "${mpi[@]}" -np 3 "$bin" tune "$job" --budget 120 --no-plot --backend mpi \
    -o "$work/mpi_$name" >"$work/m_$name.log" 2>&1 || { cat "$work/m_$name.log"; fail "$name"; }
  same gains.json "$work/local_$name" "$work/mpi_$name"
  same evaluations.csv "$work/local_$name" "$work/mpi_$name"
done
echo "mpi_tune.sh: 4 scenarios as work items, with and without pruning: the local results"

# µ = 0.003 does not survive 10^log10 (0.0030000000000000009): only an exact point gives it
jq '.controller.mu.value = 0.003' "$work/local/gains.json" >"$work/warm_gains.json"
jq --arg dir "$source/experiments/robot2dof/" --arg gains "$work/warm_gains.json" \
  '.experiment = $dir + .experiment | .warm_start = $gains' \
  "$source/experiments/robot2dof/tune_fintsc.json" >"$work/warm.json"
"$bin" tune "$work/warm.json" --budget 60 --no-plot -o "$work/local_warm" >"$work/lw.log" 2>&1 ||
  { cat "$work/lw.log"; fail "local warm start"; }
"${mpi[@]}" -np 3 "$bin" tune "$work/warm.json" --budget 60 --no-plot --backend mpi \
  -o "$work/mpi_warm" >"$work/mw.log" 2>&1 || { cat "$work/mw.log"; fail "warm start, -np 3"; }
same gains.json "$work/local_warm" "$work/mpi_warm"
same evaluations.csv "$work/local_warm" "$work/mpi_warm"
echo "mpi_tune.sh: a warm start over MPI: the local results"

pareto=$source/experiments/robot2dof/pareto_fintsc.json
pareto_same() {  # every file of a Pareto job's result but the summary (its wall times)
  for f in pareto.csv evaluations.csv gains.json gains_point_1.json tuned_experiment.json; do
    same "$f" "$1" "$2"
  done
}
"$bin" tune "$pareto" --budget 600 --no-plot -o "$work/pareto_local" >"$work/pl.log" 2>&1 ||
  { cat "$work/pl.log"; fail "local Pareto job"; }
"${mpi[@]}" -np 3 "$bin" tune "$pareto" --budget 600 --no-plot --backend mpi \
  -o "$work/pareto_mpi" >"$work/pm.log" 2>&1 || { cat "$work/pm.log"; fail "Pareto job, -np 3"; }
# a whole candidate is one work item: every NSGA-II evaluation went to the workers
# (stdout and stderr share the log, so the line may be split anywhere before its number)
items() { grep -o '[0-9][0-9]* work items on the workers' "$1" | grep -o '^[0-9]*'; }
[ "$(items "$work/pm.log")" = "$(jq .evaluations "$work/pareto_mpi/summary.json")" ] ||
  fail "the Pareto job's work items ($(items "$work/pm.log")) are not its evaluations"
pareto_same "$work/pareto_local" "$work/pareto_mpi"
set +e
"${mpi[@]}" -np 3 "$bin" tune "$pareto" --budget 600 --no-plot --backend mpi --time 1 \
  -o "$work/pareto_cut" >"$work/pc.log" 2>&1
status=$?
set -e
[ "$status" = 5 ] || { cat "$work/pc.log"; fail "a Pareto job with --time 1 exited $status, not 5"; }
[ "$(items "$work/pc.log")" -gt 0 ] || fail "the stopped Pareto job used no worker"
"${mpi[@]}" -np 2 "$bin" tune "$pareto" --budget 600 --no-plot --backend mpi \
  --resume "$work/pareto_cut" -o "$work/pareto_cut" >"$work/pr.log" 2>&1 ||
  { cat "$work/pr.log"; fail "Pareto resume, -np 2"; }
grep -q "calls answered from the checkpoint" "$work/pr.log" || fail "the Pareto resume replayed nothing"
[ "$(items "$work/pr.log")" -gt 0 ] || fail "the resumed Pareto job used no worker"
pareto_same "$work/pareto_local" "$work/pareto_cut"
echo "mpi_tune.sh: a Pareto job over MPI, and stopped with 3 ranks, resumed with 2: the local files"

fronts=$source/experiments/compare/arm_mu_fronts.json
"$bin" compare "$fronts" --smoke --no-plot -o "$work/fronts_local" >"$work/fl.log" 2>&1 ||
  { cat "$work/fl.log"; fail "local comparison of fronts"; }
"${mpi[@]}" -np 3 "$bin" compare "$fronts" --smoke --no-plot --backend mpi \
  -o "$work/fronts_mpi" >"$work/fm.log" 2>&1 || { cat "$work/fm.log"; fail "fronts, -np 3"; }
runs=0
for f in $(cd "$work/fronts_local" && find runs -name pareto.csv | sort); do
  same "$f" "$work/fronts_local" "$work/fronts_mpi"
  runs=$((runs + 1))
done
[ "$runs" -ge 2 ] || fail "the comparison of fronts ran $runs Pareto jobs"
[ "$(items "$work/fm.log")" -gt 0 ] || fail "the comparison of fronts used no worker"
for f in $(cd "$work/fronts_local" && find . -maxdepth 1 -name "*.csv" | sort); do
  same "$f" "$work/fronts_local" "$work/fronts_mpi"
done
echo "mpi_tune.sh: a comparison of fronts ($runs Pareto jobs) over MPI: the local results"

# one scenario, no held-out set and a 6000 s horizon: a simulation takes seconds, so the
# limit fires with every worker's first item in flight; a worker that ignored the cancel
# would finish it, and NSGA-II would keep that evaluation
jq --arg dir "$source/experiments/robot2dof/" '.experiment = $dir + .experiment
  | .scenarios = [.scenarios[0]] | del(.holdout)
  | .experiment_patch.scenario.horizon = 6000' "$pareto" >"$work/pareto_long.json"
set +e
"${mpi[@]}" -np 3 "$bin" tune "$work/pareto_long.json" --budget 100 --no-plot --backend mpi \
  --time 1 -o "$work/pareto_long" >"$work/plong.log" 2>&1
status=$?
set -e
[ "$status" = 5 ] || { cat "$work/plong.log"; fail "the long Pareto job exited $status, not 5"; }
[ "$(items "$work/plong.log")" -ge 1 ] || fail "the long Pareto job sent no work item"
[ "$(jq .evaluations "$work/pareto_long/summary.json")" = 0 ] ||
  fail "a Pareto evaluation completed after the time limit: the workers were not cancelled"
echo "mpi_tune.sh: the time limit cancels a Pareto job's simulations on the workers"
