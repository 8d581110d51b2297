#!/bin/bash
# 7 alternating pairs of syntune tune --default on 1 and 2 threads, without and with plots,
# in the current folder (o1, o2), their gains.json compared.
# usage: tune_default_pairs.sh SYNTUNE > tune_default_pairs.txt
S=${1:?the syntune binary}
. "$(dirname "$0")/percore.sh"
header
echo "# per-core check before: $(percore)"
for plot in "--no-plot" ""; do
  echo "# syntune tune --default $plot --threads T, 7 alternating pairs: seconds(1) seconds(2) ratio"
  for i in 1 2 3 4 5 6 7; do
    rm -rf o1 o2
    a=$( { TIMEFORMAT=%R; time $S tune --default $plot --threads 1 -o o1 >/dev/null 2>&1; } 2>&1 )
    b=$( { TIMEFORMAT=%R; time $S tune --default $plot --threads 2 -o o2 >/dev/null 2>&1; } 2>&1 )
    same=$(cmp -s o1/gains.json o2/gains.json && echo same || echo DIFFER)
    echo "$a $b $(python3 -c "print(f'{$a/$b:.3f}x')") gains $same"
  done
done
echo "# per-core check after: $(percore)"
