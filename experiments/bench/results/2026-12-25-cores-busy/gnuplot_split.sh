#!/bin/bash
# Would a third gnuplot process (the control plot apart from the tracking plots) shorten the
# plots' stage on 2 cores? In the folder of a `syntune tune --default` run: its script split
# at "set output 'control.png'" (the first 5 lines, the look, go to both parts), timed alone
# and side by side, 3 rounds. usage: gnuplot_split.sh TUNED_FOLDER
cd "${1:?a tuned folder}" || exit 1
n=$(grep -n "^set output 'control.png'" tuning.gnuplot | cut -d: -f1)
head -$((n - 1)) tuning.gnuplot > /tmp/split_tracking.gp; echo "set output" >> /tmp/split_tracking.gp
{ head -5 tuning.gnuplot; tail -n +"$n" tuning.gnuplot; } > /tmp/split_control.gp
sed 's/^set terminal .*/set terminal unknown/' tuning.gnuplot > /tmp/split_unknown.gp
t() { /usr/bin/time -f "$1 %e s" bash -c "$2" 2>&1 >/dev/null | grep -v WARNING | grep -v "No output"; }
for i in 1 2 3; do
  t "whole_script" "gnuplot tuning.gnuplot"
  t "tracking_part" "gnuplot /tmp/split_tracking.gp"
  t "control_part" "gnuplot /tmp/split_control.gp"
  t "terminal_unknown" "gnuplot /tmp/split_unknown.gp 2>/dev/null"
  t "empty_gnuplot" "echo | gnuplot"
  t "today_two_side_by_side" "gnuplot tuning.gnuplot & gnuplot convergence.gnuplot & wait"
  t "three_side_by_side" "gnuplot /tmp/split_tracking.gp & gnuplot /tmp/split_control.gp & gnuplot convergence.gnuplot & wait"
done | sort
rm -f /tmp/split_*.gp tracking_theta*.png control.png convergence.png 2>/dev/null
