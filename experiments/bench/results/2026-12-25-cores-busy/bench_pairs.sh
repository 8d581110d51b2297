#!/bin/bash
# One run of BM_TuneDefaultSpeedup, with the per-core check before and after it.
# usage: bench_pairs.sh build/tests/syntune_bench_tuner > FILE
B=${1:?the syntune_bench_tuner binary}
percore() { for c in 0 1; do echo -n "cpu$c $(taskset -c $c python3 -c 'import time
t=time.time()
s=0
for i in range(5_000_000): s+=i
print(round(time.time()-t,3))') s; "; done; }
echo "# $(date -u '+%F %H:%M') UTC, commit $(git -C /work/main rev-parse --short HEAD 2>/dev/null), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# per-core check before: $(percore)"
"$B" --benchmark_filter=TuneDefault 2>&1 | grep -E "^BM_|^Run on|^Load"
echo "# per-core check after: $(percore)"
