#!/bin/bash
# One run of BM_TuneDefaultSpeedup, with the per-core check before and after it.
# usage: bench_pairs.sh build/tests/syntune_bench_tuner > FILE
B=${1:?the syntune_bench_tuner binary}
. "$(dirname "$0")/percore.sh"
header
echo "# per-core check before: $(percore)"
"$B" --benchmark_filter=TuneDefault 2>&1 | grep -E "^BM_|^Run on|^Load"
echo "# per-core check after: $(percore)"
