# Fig. 9: structured singular value for robust stability against the real parameter
# variations of Sec. 4 (wn +-15 %, zeta +-5 %), with and without the DOB.
# Data: gen_fig9 -> fig9_dob.dat (Fig. 3 reading (b)), fig9_inner.dat (reading (a)),
# fig9_nodob.dat; columns f_Hz w mu_upper mu_lower mu_upper_complex inv_mult_cover.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set logscale x
set logscale y
set format x "10^{%T}"
set xlabel "frequency [Hz]"
set ylabel "{/Symbol m} (real parametric uncertainty)"
set xrange [10:3000]
# upper bounds more than three decades below a sweep's peak are valid but not minimized
# (MuOptions::upper_floor_rel = 1e-3), so the plot starts at 1e-3
set yrange [1e-3:20]
set key top right font ",8"
set title "Fig. 9: SSV for robust stability"
plot dat('fig9_dob.dat')   u 1:3 w l ls 1 t "upper bound, with DOB (reading b)", \
     dat('fig9_dob.dat')   u 1:4 w p pt 7 ps 0.35 lc rgb "#0b4f9c" t "lower bound, with DOB", \
     dat('fig9_nodob.dat') u 1:3 w l ls 2 t "upper bound, without DOB", \
     dat('fig9_nodob.dat') u 1:4 w p pt 6 ps 0.35 lc rgb "#c0392b" t "lower bound, without DOB", \
     dat('fig9_inner.dat') u 1:3 w l ls 3 t "upper bound, with DOB (reading a)", \
     dat('fig9_dob.dat')   u 1:5 w l ls 5 t "parameters as complex (D only), with DOB", \
     1 w l lc rgb "black" dt 3 lw 1 t "{/Symbol m} = 1"
