# Fig. 9, zoomed (ours, for reading): the same data as fig9.gp on linear axes around the
# lightly damped mode (plant: wn = 510.5 rad/s, 81.2 Hz; the closed loops move it lower),
# where every value of mu above 0.05 lies. mu(M(jw)) is 1/(the smallest real perturbation that
# puts a closed-loop pole at jw); only near this lightly damped mode is that perturbation small,
# so the peaks are a fraction of a hertz wide (gen_fig9 refines the grid around each peak).
# The x-range is set from the peak frequencies, the legend sits below the axes.
# Numbers: gen_fig9 -> fig9_labels.gp. Data: gen_fig9 -> fig9_dob.dat, fig9_inner.dat,
# fig9_nodob.dat (columns as in fig9.gp).
data_dir = ARG1; out_file = ARG2
fig_height = 760
load 'figures/style.gp'
load dat('fig9_labels.gp')
min3(a, b, c) = (a < b ? (a < c ? a : c) : (b < c ? b : c))
max3(a, b, c) = (a > b ? (a > c ? a : c) : (b > c ? b : c))
xlo = floor(min3(dob_f_up, inner_f_up, nodob_f_up)) - 1.5
xhi = ceil(max3(dob_f_up, inner_f_up, nodob_f_up)) + 1.5
ytop = ceil(max3(dob_up, inner_up, nodob_up) * 1.25 * 2) / 2.0
set xlabel "frequency [Hz]"
set ylabel "{/Symbol m} (real parametric uncertainty)"
set xrange [xlo:xhi]
set yrange [0:ytop]
set bmargin at screen 0.21
set key at screen 0.5,0.065 center center maxrows 3 font ",9" width -2
set title "Fig. 9 zoomed around the lightly damped mode (linear axes, ours)"
set samples 2
set label 1 sprintf("(b) %.3f at %.2f Hz", dob_up, dob_f_up) at dob_f_up, dob_up offset 0.8,0.6 left font ",9" tc rgb "#0b4f9c"
set label 2 sprintf("(a) %.3f at %.2f Hz", inner_up, inner_f_up) at inner_f_up, inner_up offset 0.8,-0.6 left font ",9" tc rgb "#27ae60"
set label 3 sprintf("without DOB %.3f at %.2f Hz", nodob_up, nodob_f_up) at nodob_f_up, nodob_up offset 0.8,0 left font ",9" tc rgb "#c0392b"
set label 4 "{/Symbol m} = 1: robust stability needs every curve below" at graph 0.02, first 1 offset 0,0.6 font ",9"
plot 1 w l lc rgb "black" lw 1.5 dt 1 notitle, \
     dat('fig9_dob.dat')   u 1:3 w l ls 1 t "upper bound, with DOB (reading b)", \
     dat('fig9_dob.dat')   u 1:4 w lp pt 7 ps 0.5 lw 1 lc rgb "#0b4f9c" dt 1 t "lower bound, with DOB (b)", \
     dat('fig9_inner.dat') u 1:3 w l ls 3 t "upper bound, with DOB (reading a)", \
     dat('fig9_inner.dat') u 1:4 w lp pt 5 ps 0.5 lw 1 lc rgb "#27ae60" dt 1 t "lower bound, with DOB (a)", \
     dat('fig9_nodob.dat') u 1:3 w l ls 2 t "upper bound, without DOB", \
     dat('fig9_nodob.dat') u 1:4 w lp pt 6 ps 0.5 lw 1 lc rgb "#c0392b" dt 1 t "lower bound, without DOB", \
     '+' u (dob_f_up):(dob_up) w p pt 9 ps 1.3 lc rgb "#0b4f9c" notitle, \
     '+' u (inner_f_up):(inner_up) w p pt 9 ps 1.3 lc rgb "#27ae60" notitle, \
     '+' u (nodob_f_up):(nodob_up) w p pt 9 ps 1.3 lc rgb "#c0392b" notitle
