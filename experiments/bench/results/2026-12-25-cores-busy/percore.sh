#!/bin/bash
# The per-core check, sourced by the scripts of this folder: a fixed Python loop pinned to
# each vCPU with taskset, its seconds on each; and the header line of a measurement.
percore() {
  for c in 0 1; do
    echo -n "cpu$c $(taskset -c $c python3 -c 'import time
t = time.time()
s = 0
for i in range(5_000_000): s += i
print(round(time.time() - t, 3))') s; "
  done
}
header() {
  echo "# $(date -u '+%F %H:%M') UTC, commit $(git -C "$(dirname "${BASH_SOURCE[0]}")" rev-parse --short HEAD 2>/dev/null), load $(cut -d' ' -f1-3 /proc/loadavg)"
}
