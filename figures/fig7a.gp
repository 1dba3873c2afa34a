# Fig. 7(a): one-track (100 nm) step response with the Fig. 6 output disturbance, 40 kHz
# sampled-data loops, without and with the DOB (both readings of Fig. 3). Left: 0-10 s;
# right: the first 50 ms (the step).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set multiplot layout 1,2
set xlabel "time [s]"
set ylabel "position y [nm]"
set key right bottom
set title "One-track response (0-10 s)"
set xrange [0:10]
set yrange [0:160]
plot dat('fig7a.dat') using 1:2 with lines ls 5 title "reference", \
     dat('fig7a.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('fig7a.dat') using 1:4 with lines ls 3 title "DOB (a) inner loop", \
     dat('fig7a.dat') using 1:5 with lines ls 1 title "DOB (b) classical"
set title "The step (first 50 ms)"
set xrange [0:0.05]
set xlabel "time [s]"
plot dat('fig7a.dat') using 1:2 with lines ls 5 title "reference", \
     dat('fig7a.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('fig7a.dat') using 1:4 with lines ls 3 title "DOB (a)", \
     dat('fig7a.dat') using 1:5 with lines ls 1 title "DOB (b)"
unset multiplot
