#!/bin/bash
# 5 rounds of syntune tune --default on 1 and 2 threads, with and without plots, each run
# split into the chains stage (the summary's "threads busy" line: its wall time and busy
# share) and what is after it (wall - chains: the process's start, the warm start, the
# report stage), with the CPU time (user + system, gnuplot included) from /usr/bin/time.
# usage: stage_by_stage.sh SYNTUNE > cli_stages_raw.txt
S=${1:?the syntune binary}
W=$(mktemp -d)
. "$(dirname "$0")/percore.sh"
header
echo "# per-core check before: $(percore)"
echo "# threads plots wall_s chains_s chains_busy_percent after_s cpu_s"
for i in 1 2 3 4 5; do
  for T in 1 2; do
    for P in plot no-plot; do
      flag=""; [ "$P" = no-plot ] && flag=--no-plot
      rm -rf "$W/out"
      /usr/bin/time -f "%e %U %S" -o "$W/time.txt" "$S" tune --default $flag --threads $T -o "$W/out" > "$W/log.txt" 2>&1
      read -r wall user sys < "$W/time.txt"
      line=$(grep -o 'chains [0-9]* % of [0-9.]*' "$W/log.txt")
      busy=$(echo "$line" | awk '{print $2}'); chains=$(echo "$line" | awk '{print $5}')
      python3 -c "print($T, '$P', $wall, $chains, $busy, round($wall - $chains, 3), round($user + $sys, 2))"
    done
  done
done
echo "# per-core check after: $(percore)"
rm -rf "$W"
