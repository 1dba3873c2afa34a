# The trade-off the sweep shows (gen_consistency -> consistency_designs.dat): Fig. 7 tracking error
# with the DOB (reading (b)) against the Q-filter's -3 dB cut-off, for every design of the family
# (ours), marked by whether it is robustly stable over the box with |S| <= 6 dB and Q(0) = 0 dB.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Stated outcomes against each other (sweep of ours): tracking error vs Q cut-off"
set logscale xy
set xrange [20:1000]
set yrange [0.5:40]
set xlabel "Q-filter -3 dB cut-off [Hz]"
set ylabel "Fig. 7 tracking error with the DOB [nm]"
set key bottom right box opaque
set arrow from 50, graph 0 to 50, graph 1 nohead dt 2 lc rgb "#888888"
plot dat('consistency_designs.dat') u 7:11 w p pt 6 ps 1.0 lc rgb "#999999" t "every design", \
     ''  u 7:(($12 == 1 && $13 == 1) ? $11 : 1/0) w p pt 7 ps 0.9 lc rgb "#1f5fbf" t "robustly stable (box) and |S| <= 6 dB", \
     ''  u 7:(($12 == 1 && $13 == 1 && $14 == 1) ? $11 : 1/0) w p pt 9 ps 1.4 lc rgb "#c0392b" t "... and Q(0) = 0 dB (integral action)", \
     1 w l ls 5 t "stated: < 1 nm", \
     1/0 w l dt 2 lc rgb "#888888" t "stated Q cut-off 50 Hz"
