# Classical DOB baseline beside the loop-shaping DOB: output sensitivity d_out -> y on the
# nominal plant G_x, the same K_x in every loop (paper_repro/lib/baseline.hpp). Data:
# gen_baseline -> baseline_sensitivity.dat (f_Hz, |S| dB: K_x alone, classical DOB,
# loop-shaping (b), loop-shaping (a)).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Output sensitivity d_{out} -> y: classical vs loop-shaping DOB"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set xlabel "frequency [Hz]"
set ylabel "|S(j{/Symbol w})| [dB]"
set yrange [-90:15]
set ytics 10
set key bottom right Left reverse
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set label 1 "50 Hz (Q_c cut-off)" at 50, graph 0.95 offset 0.5,0
plot dat('baseline_sensitivity.dat') u 1:4 w l ls 1 t "loop-shaping DOB, reading (b)", \
     ''                              u 1:5 w l ls 3 t "loop-shaping DOB, reading (a)", \
     ''                              u 1:3 w l ls 4 t "classical DOB, binomial Q_{3,2}", \
     ''                              u 1:2 w l ls 2 t "without DOB", \
     6 w l ls 5 t "6 dB"
