# Fig. 6: the output disturbance (top) and how the steady-state errors depend on its unknown
# corner frequency (bottom; the corner used for Figs. 6 and 7 is calibrated on the no-DOB 13 nm).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
load dat('fig6_labels.gp')
fc = corner_hz
set multiplot layout 2,1
set xlabel "time [s]"
set ylabel "d [nm]"
set title sprintf("Fig. 6: output disturbance (seeded low-pass noise, corner %.3g Hz calibrated, max |d| = %.0f nm)", fc, d_max_nm)
set yrange [-1.1 * d_max_nm : 1.1 * d_max_nm]
set xrange [0:10]
plot dat('fig6.dat') using 1:2 with lines ls 1 title "d(t)"
set title "Fig. 6 (ours): steady-state tracking error vs. the disturbance's unknown corner frequency"
set logscale xy
set xrange [*:*]
set yrange [*:*]
set format y "%g"
set xlabel "corner frequency f_c [Hz]"
set ylabel "max |y - r| [nm]"
set key left top
set arrow 1 from fc, graph 0 to fc, graph 1 nohead ls 5
set label 1 sprintf("calibrated corner f_c = %.3g Hz\n(no-DOB error = %.0f nm there)", fc, claim_nodob_nm) at fc, graph 0.12 left offset 0.5,0 font ",9"
if (exists("overlap_a0_text")) set label 2 overlap_a0_text at graph 0.6, graph 0.3 font ",9"
plot dat('fig6_sweep.dat') using 1:2 with linespoints ls 2 pt 6 title "without DOB", \
     dat('fig6_sweep.dat') using 1:3 with linespoints ls 3 pt 4 title "DOB, reading (a)", \
     dat('fig6_sweep.dat') using 1:4 with linespoints ls 1 pt 7 title "DOB, reading (b)", \
     claim_nodob_nm with lines ls 5 title sprintf("%.0f nm (paper, no DOB)", claim_nodob_nm), \
     claim_dob_nm with lines ls 4 title sprintf("%.0f nm (paper, DOB: below this)", claim_dob_nm)
unset multiplot
