# Fig. 9, zoomed (ours, for reading): the same data as fig9.gp on linear axes around the
# lightly damped mode (plant: wn = 510.5 rad/s, 81.2 Hz; the closed loops move it to 76-80 Hz),
# where every value of mu above 0.05 lies. mu(M(jw)) is 1/(the smallest real perturbation that puts a
# closed-loop pole at jw); only near this lightly damped mode is that perturbation small, so
# the peaks are a fraction of a hertz wide, and the log-log view of fig9.gp shows them a few
# pixels wide.
# Data: gen_fig9 -> fig9_dob.dat, fig9_inner.dat, fig9_nodob.dat (columns as in fig9.gp).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set xlabel "frequency [Hz]"
set ylabel "{/Symbol m} (real parametric uncertainty)"
set xrange [75:81]
set yrange [0:4]
set key top right font ",8"
set title "Fig. 9 zoomed around the lightly damped mode (linear axes)"
plot dat('fig9_dob.dat')   u 1:3 w l ls 1 t "upper bound, with DOB (reading b)", \
     dat('fig9_dob.dat')   u 1:4 w p pt 7 ps 0.45 lc rgb "#0b4f9c" t "lower bound, with DOB", \
     dat('fig9_nodob.dat') u 1:3 w l ls 2 t "upper bound, without DOB", \
     dat('fig9_nodob.dat') u 1:4 w p pt 6 ps 0.45 lc rgb "#c0392b" t "lower bound, without DOB", \
     dat('fig9_inner.dat') u 1:3 w l ls 3 t "upper bound, with DOB (reading a)", \
     1 w l lc rgb "black" dt 3 lw 1 t "{/Symbol m} = 1"
