# Fig. 5: frequency response of the Q-filter, ours (Eq. (10) from the design) and the
# printed Eq. (15). Data: gen_fig5 -> fig5.dat (f_Hz, |Q| dB, phase, printed |Q| dB, phase, ...).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set multiplot layout 2,1 title "Fig. 5: Q-filter  Q = -K_{DOB}G_x/(1-K_{DOB}G_x)"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set lmargin 10
set ylabel "magnitude [dB]"
set yrange [-120:10]
set ytics 20
set key bottom left Left reverse
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set label 1 "50 Hz" at 50, graph 0.92 offset 0.5,0
plot dat('fig5.dat') u 1:2 w l ls 1 t "ours: Eq. (10) from K_{DOB}, G_x", \
     ''              u 1:4 w l ls 2 t "printed Eq. (15)", \
     -3 w l ls 5 t "-3 dB (from 0 dB)"
unset label 1
set xlabel "frequency [Hz]"
set ylabel "phase [deg]"
set yrange [-300:210]
set ytics 90
set key bottom left Left reverse
plot dat('fig5.dat') u 1:3 w l ls 1 t "ours: Eq. (10)", \
     ''              u 1:5 w l ls 2 t "printed Eq. (15)"
unset multiplot
