# Fig. 8: output sensitivity d_out -> y with and without the DOB, for both readings of Fig. 3
# (synthesis/dob.hpp). Top: |S|, our peaks (H-inf norms) marked against the paper's "about
# 4 dB" and the 6 dB specification. Bottom: what the DOB changes, 20 log10 |S_DOB/S_noDOB|, with
# its peak (the other reading of "about 4 dB"). The grid is refined at the lightly damped poles
# and zeros (the notch at the plant's mode is resolved). Numbers: gen_fig8 -> fig8_labels.gp.
# Data: gen_fig8 -> fig8.dat (f_Hz, |S| dB without, (a), (b); ratio (a), (b) dB).
# Overlay (forensics, ours): the printed Eq. (15) Q in the classical DOB (hypothesis):
# gen_hypotheses -> hyp_printed_q_fig8.dat (f_Hz, |S| dB, ratio dB), hyp_labels.gp.
data_dir = ARG1; out_file = ARG2
fig_height = 900
load 'figures/style.gp'
load dat('fig8_labels.gp')
load dat('hyp_labels.gp')
set multiplot layout 2,1 title "Fig. 8: output sensitivity d_{out} → y with and without the DOB"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set lmargin 10
set rmargin 3
set ylabel "|S(j{/Symbol w})| [dB]"
set yrange [-70:15]
set ytics 10
set key bottom right Left reverse font ",9"
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set label 1 "50 Hz" at 50, graph 0.06 offset 0.5,0 font ",9"
set label 2 sprintf("peak (b) %.2f dB at %.0f Hz\npeak (a) %.2f dB at %.0f Hz\nno DOB %.2f dB at %.0f Hz", peak_b, peak_b_hz, peak_a, peak_a_hz, peak_nodob, peak_nodob_hz) \
    at peak_b_hz, peak_b + 9 center font ",9"
set arrow 3 from peak_b_hz, peak_b + 4.5 to peak_b_hz, peak_b + 0.5 head filled size screen 0.01,20 lc rgb "#000000"
set label 4 overlap_a0_text at graph 0.02, graph 0.93 font ",9"
plot paper_peak_db w l lc rgb "#000000" lw 1 dt 2 t "paper: peak about 4 dB", \
     spec_db w l ls 5 t "6 dB specification (Sec. 4)", \
     dat('fig8.dat') u 1:2 w l ls 2 t "without DOB: u = K_x(y-r)", \
     ''              u 1:3 w l ls 3 t "with DOB, reading (a): u = K_x(y-r) + K_{DOB}y", \
     ''              u 1:4 w l ls 1 t "with DOB, reading (b): u = (1-Q)^{-1}(u_x - QG^{-1}y)", \
     dat('hyp_printed_q_fig8.dat') u 1:2 w l ls 4 lw 1.2 t sprintf("printed Eq. (15) Q (hypothesis), reading (b): peak %.2f dB at %.0f Hz", pq_s_peak, pq_s_peak_hz)
unset label 2
unset label 4
unset arrow 3
set xlabel "frequency [Hz]"
set ylabel "20 log_{10} |S_{DOB}/S_{noDOB}| [dB]"
set yrange [*:*]
set ytics auto
set key bottom right Left reverse font ",9"
set label 2 sprintf("peak (b) %.2f dB at %.0f Hz", ratio_peak_b, ratio_peak_b_hz) at ratio_peak_b_hz, ratio_peak_b offset 0,1.2 center font ",9"
set label 5 sprintf("peak (a) %.2f dB at %.0f Hz", ratio_peak_a, ratio_peak_a_hz) at ratio_peak_a_hz, ratio_peak_a right offset -1,0.3 font ",9"
plot paper_peak_db w l lc rgb "#000000" lw 1 dt 2 t "paper: about 4 dB", \
     0 w l ls 5 notitle, \
     dat('fig8.dat') u 1:5 w l ls 3 t "reading (a) / no DOB", \
     ''              u 1:6 w l ls 1 t "reading (b) / no DOB", \
     dat('hyp_printed_q_fig8.dat') u 1:3 w l ls 4 lw 1.2 t sprintf("printed Eq. (15) Q (hypothesis) / no DOB: worst below 50 Hz %+.2f dB", pq_lowfreq_worst), \
     '+' u (ratio_peak_b_hz):(ratio_peak_b) w p pt 7 ps 1.0 lc rgb "#0b4f9c" notitle, \
     '+' u (ratio_peak_a_hz):(ratio_peak_a) w p pt 7 ps 1.0 lc rgb "#27ae60" notitle
unset multiplot
