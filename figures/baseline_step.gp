# Classical DOB baseline in the time domain: one-track (100 nm) step with the Fig. 6 output
# disturbance, 40 kHz sampled-data loops, the same K_x, disturbance and discretization as
# Fig. 7 (paper_repro/lib/time_study.hpp). Left: the step (first 50 ms); right: the
# steady-state error y - r in the window of Fig. 7(b). Data: gen_baseline -> baseline_step.dat,
# baseline_steady.dat.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set multiplot layout 1,2
set xlabel "time [s]"
set ylabel "position y [nm]"
set key right bottom
set title "The step (first 50 ms)"
set xrange [0:0.05]
plot dat('baseline_step.dat') using 1:2 with lines ls 5 title "reference", \
     dat('baseline_step.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('baseline_step.dat') using 1:4 with lines ls 1 title "loop-shaping DOB (b)", \
     dat('baseline_step.dat') using 1:6 with lines ls 4 title "classical DOB (binomial Q)"
set title "Steady-state tracking error"
set xrange [*:*]
set ylabel "y - r [nm]"
set key right top
set yrange [-16:16]
set ytics 2
plot dat('baseline_steady.dat') using 1:2 with lines ls 2 title "without DOB", \
     dat('baseline_steady.dat') using 1:3 with lines ls 1 title "loop-shaping DOB (b)", \
     dat('baseline_steady.dat') using 1:5 with lines ls 4 title "classical DOB", \
     1 with lines ls 5 notitle, -1 with lines ls 5 title "±1 nm (paper)"
unset multiplot
