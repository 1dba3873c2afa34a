# Fig. 7(a): one-track (100 nm) step response with the Fig. 6 output disturbance, 40 kHz
# sampled-data loops, without and with the DOB (both readings of Fig. 3). Left: 0-10 s;
# right: the first 50 ms (the step). Whether curves lie on top of each other at this scale is
# decided by gen_fig7 (largest difference below 1 % of the plotted range) and said on the plot.
# Numbers: gen_fig7 -> fig7_labels.gp. Data: gen_fig7 -> fig7a.dat.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
load dat('fig7_labels.gp')
ypad = 0.05 * (y_max_nm - y_min_nm)
set multiplot layout 1,2 title sprintf("Fig. 7(a): one-track step with the Fig. 6 disturbance (corner %.3g Hz, calibrated on the no-DOB 13 nm), 40 kHz", corner_hz) font ",10"
set xlabel "time [s]"
set ylabel "position y [nm]"
set key right bottom font ",8"
set title "0-10 s" font ",10"
set xrange [0:10]
set yrange [y_min_nm - ypad : y_max_nm + ypad]
set label 1 overlap_0b_text."\n".overlap_ab_text at graph 0.03, graph 0.62 font ",8"
plot dat('fig7a.dat') using 1:2 with lines ls 5 title "reference", \
     dat('fig7a.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('fig7a.dat') using 1:4 with lines ls 3 title "DOB (a) inner loop", \
     dat('fig7a.dat') using 1:5 with lines ls 1 title "DOB (b) classical"
unset label 1
set title "the step (first 50 ms)"
set xrange [0:0.05]
set xlabel "time [s]"
plot dat('fig7a.dat') using 1:2 with lines ls 5 title "reference", \
     dat('fig7a.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('fig7a.dat') using 1:4 with lines ls 3 title "DOB (a)", \
     dat('fig7a.dat') using 1:5 with lines ls 1 title "DOB (b)"
unset multiplot
