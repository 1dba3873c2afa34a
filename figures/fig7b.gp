# Fig. 7(b): steady-state tracking error y - r (zoom), same runs as Fig. 7(a); the dotted
# lines are the continuous-time loop on the same disturbance (cross-check).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set xlabel "time [s]"
set ylabel "y - r [nm]"
set title "Steady-state response of one track: tracking error"
set key right top
set yrange [-16:16]
set ytics 2
plot dat('fig7b.dat') using 1:2 with lines ls 2 title "without DOB", \
     dat('fig7b.dat') using 1:3 with lines ls 3 title "DOB (a) inner loop", \
     dat('fig7b.dat') using 1:4 with lines ls 1 title "DOB (b) classical", \
     dat('fig7b.dat') using 1:5 with lines lc rgb "#000000" lw 0.8 dt 3 title "without DOB, continuous loop", \
     1 with lines ls 5 notitle, -1 with lines ls 5 title "±1 nm (paper)"
