# Fig. 8: output sensitivity d_out -> y with and without the DOB, for both readings of Fig. 3
# (synthesis/dob.hpp). Data: gen_fig8 -> fig8.dat (f_Hz, |S| dB without, (a), (b)).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Fig. 8: output sensitivity d_{out} -> y (with and w/o DOB)"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set xlabel "frequency [Hz]"
set ylabel "|S(j{/Symbol w})| [dB]"
set yrange [-70:15]
set ytics 10
set key bottom right Left reverse
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set label 1 "50 Hz" at 50, graph 0.95 offset 0.5,0
plot dat('fig8.dat') u 1:3 w l ls 1 t "with DOB, reading (a): u = K_x(y-r) + K_{DOB}y", \
     ''              u 1:4 w l ls 3 t "with DOB, reading (b): u = (1-Q)^{-1}(u_x - QG^{-1}y)", \
     ''              u 1:2 w l ls 2 t "without DOB: u = K_x(y-r)", \
     6 w l ls 5 t "6 dB"
