# Plots a stance-sim telemetry CSV (docs/sim-node.md) into a PNG, two panels:
#   top     the applied joint torques (tau_<joint>, named by joint) against simulated time;
#   bottom  each stage's compute time and the simulator's state-to-command
#           latency per tick [us], log scale.
#
#   gnuplot -e "telemetry='run/telemetry.csv'; output='run.png'" deploy/plot-telemetry.gnuplot
#
# Also accepted: infile/outfile variables (what deploy/stance-launch passes)
# or positional arguments:  gnuplot -c deploy/plot-telemetry.gnuplot FILE.csv OUT.png
# Without any: telemetry.csv -> run.png in the current directory.

if (exists("telemetry")) { file = telemetry } else { if (exists("infile")) { file = infile } else { if (exists("ARG1") && strlen(ARG1) > 0) { file = ARG1 } else { file = "telemetry.csv" } } }
if (exists("output")) { png = output } else { if (exists("outfile")) { png = outfile } else { if (exists("ARG2") && strlen(ARG2) > 0) { png = ARG2 } else { png = "run.png" } } }

# pngcairo when this gnuplot has it (Debian's gnuplot-nox does), else libgd's png.
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
  set terminal pngcairo size 1400,1000 enhanced font "Sans,10"
} else {
  set terminal png size 1400,1000
}
set output png

set datafile separator ","
set datafile missing "nan"
set datafile columnheaders  # the first line names the columns

# Columns: tick, t, base_z, height_error, tilt_deg, mode, reason, command,
# 10 latency columns (9..18), then the nq tau_<joint> columns from column 19.
# "every ::1" leaves out tick 0: its latency is the startup discovery.
stats file using 2 nooutput
ncol = STATS_columns  # the last three are base_x, base_y, budget_us
first_tau = 19
t_end = STATS_max

set multiplot layout 2,1 title sprintf("stance-sim telemetry: %s", file) noenhanced
set grid
set xrange [0:t_end]
set key outside right top noenhanced

set title "Applied joint torques"
set xlabel "simulated time [s]"
set ylabel "tau [N m]"
plot for [i=first_tau:ncol-3] file using 2:i every ::1 with lines lw 1 title columnhead(i)

set title "Per-stage compute time and state-to-command latency (per tick)"
set ylabel "[us]"
set logscale y
set format y "10^{%T}"
plot file using 2:10 every ::1 with points pt 7 ps 0.12 lc rgb "#1f77b4" title "estimator", \
     file using 2:11 every ::1 with points pt 7 ps 0.12 lc rgb "#2ca02c" title "phase1", \
     file using 2:12 every ::1 with points pt 7 ps 0.12 lc rgb "#9467bd" title "phase2", \
     file using 2:13 every ::1 with points pt 7 ps 0.12 lc rgb "#ff7f0e" title "actuation", \
     file using 2:9 every ::1 with points pt 7 ps 0.15 lc rgb "#d62728" title "state to command", \
     1000 with lines dt 2 lc rgb "black" title "1 ms period"
unset multiplot
unset output
