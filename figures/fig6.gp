# Fig. 6: the output disturbance (top) and how the steady-state errors depend on its unknown
# corner frequency (bottom; the corner used for Figs. 6 and 7 is calibrated on the no-DOB 13 nm).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
stats dat('fig6_corner.dat') using 1 nooutput
fc = STATS_min
set multiplot layout 2,1
set xlabel "time [s]"
set ylabel "d [nm]"
set title sprintf("Output disturbance (seeded low-pass noise, corner %.3g Hz, max |d| = 50 nm)", fc)
set yrange [-55:55]
set xrange [0:10]
plot dat('fig6.dat') using 1:2 with lines ls 1 title "d(t)"
set title "Steady-state tracking error vs. disturbance corner frequency"
set logscale xy
set xrange [*:*]
set yrange [*:*]
set format y "%g"
set xlabel "corner frequency f_c [Hz]"
set ylabel "max |y - r| [nm]"
set key left top
set arrow 1 from fc, graph 0 to fc, graph 1 nohead ls 5
plot dat('fig6_sweep.dat') using 1:2 with linespoints ls 2 pt 6 title "without DOB", \
     dat('fig6_sweep.dat') using 1:3 with linespoints ls 3 pt 4 title "DOB, reading (a)", \
     dat('fig6_sweep.dat') using 1:4 with linespoints ls 1 pt 7 title "DOB, reading (b)", \
     13 with lines ls 5 title "13 nm (paper, no DOB)", \
     1 with lines ls 4 title "1 nm (paper, DOB)"
unset multiplot
