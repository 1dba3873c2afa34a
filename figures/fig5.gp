# Fig. 5: frequency response of the Q-filter, ours (Eq. (10) from the design) and the
# printed Eq. (15), on a grid refined at the lightly damped roots (the notch is resolved).
# |Q(0)| ours vs printed, the -3 dB cut-offs and what the notch is are annotated; every number
# comes from gen_fig5 (fig5_labels.gp).
# Data: gen_fig5 -> fig5.dat (f_Hz, |Q| dB, phase, printed |Q| dB, phase, ...).
data_dir = ARG1; out_file = ARG2
fig_height = 820
load 'figures/style.gp'
load dat('fig5_labels.gp')
set multiplot layout 2,1 title "Fig. 5: Q-filter  Q = -K_{DOB}G_x/(1-K_{DOB}G_x)"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set lmargin 10
set rmargin 3
set ylabel "magnitude [dB]"
set yrange [-120:10]
set ytics 20
set key bottom left Left reverse font ",9"
set samples 2
set arrow 1 from paper_cutoff_hz, graph 0 to paper_cutoff_hz, graph 1 nohead ls 5
set label 1 sprintf("paper: cut-off %g Hz", paper_cutoff_hz) at paper_cutoff_hz, graph 0.97 right offset -0.4,0 font ",9"
set label 2 sprintf("|Q(0)|: ours %.3f (%.2f dB), printed Eq. (15) %.3f (%.2f dB)", q_dc_ours, q_dc_ours_db, q_dc_printed, q_dc_printed_db) \
    at graph 0.02, graph 0.42 font ",9"
set label 3 sprintf("-3 dB from |Q(0)|: ours %.1f Hz, printed %.1f Hz", q_cutoff_ours_hz, q_cutoff_printed_hz) at graph 0.02, graph 0.35 font ",9"
if (exists("notch_text")) {
    set label 4 notch_text at notch_hz * 1.6, notch_db - 6 left font ",9"
    set arrow 4 from notch_hz * 1.55, notch_db - 5 to notch_hz * 1.03, notch_db head filled size screen 0.008,20 lc rgb "#000000"
}
plot dat('fig5.dat') u 1:2 w l ls 1 t "ours: Eq. (10) from K_{DOB}, G_x", \
     ''              u 1:4 w l ls 2 t "printed Eq. (15)", \
     q_dc_ours_db - 3 w l ls 5 t "-3 dB from our |Q(0)|", \
     '+' u (q_cutoff_ours_hz):(q_dc_ours_db - 3) w p pt 7 ps 1 lc rgb "#0b4f9c" notitle, \
     '+' u (q_cutoff_printed_hz):(q_dc_printed_db - 3) w p pt 6 ps 1 lc rgb "#c0392b" notitle
unset label 1
unset label 2
unset label 3
unset label 4
unset arrow 4
set xlabel "frequency [Hz]"
set ylabel "phase [deg]"
set yrange [-300:210]
set ytics 90
set key bottom left Left reverse
plot dat('fig5.dat') u 1:3 w l ls 1 t "ours: Eq. (10)", \
     ''              u 1:5 w l ls 2 t "printed Eq. (15)"
unset multiplot
