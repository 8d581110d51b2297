#!/bin/bash
# alternating pairs of syntune tune --default on 1 and 2 threads
S=/tmp/pairs/syntune
percore() { for c in 0 1; do echo "# cpu$c $(taskset -c $c python3 /tmp/loop.py) s"; done; }
echo "# $(date -u '+%F %H:%M') UTC, commit $(git -C /work/main rev-parse --short HEAD), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# per-core check before:"; percore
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
echo "# per-core check after:"; percore
