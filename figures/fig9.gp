# Fig. 9: structured singular value for robust stability against the real parameter
# variations of Sec. 4 (wn +-15 %, zeta +-5 %), with and without the DOB. The grid is refined
# at the closed-loop modes and again around each peak (gen_fig9), every peak is annotated
# against mu = 1, and the secondary bump above 150 Hz is named. Numbers: gen_fig9 ->
# fig9_labels.gp. Data: gen_fig9 -> fig9_dob.dat (Fig. 3 reading (b)), fig9_inner.dat
# (reading (a)), fig9_nodob.dat; columns f_Hz w mu_upper mu_lower mu_upper_complex inv_mult_cover.
# Overlay (forensics, ours): the printed Eq. (15) Q in the classical DOB (hypothesis):
# gen_hypotheses -> hyp_printed_q_fig9.dat (f_Hz mu_upper mu_lower), hyp_labels.gp.
data_dir = ARG1; out_file = ARG2
fig_height = 760
load 'figures/style.gp'
load dat('fig9_labels.gp')
load dat('hyp_labels.gp')
set logscale x
set logscale y
set format x "10^{%T}"
set xlabel "frequency [Hz]"
set ylabel "{/Symbol m} (real parametric uncertainty)"
set xrange [10:3000]
# upper bounds more than three decades below a sweep's peak are valid but not minimized
# (MuOptions::upper_floor_rel = 1e-3), so the plot starts at 1e-3
set yrange [1e-3:30]
set bmargin at screen 0.21
set key at screen 0.5,0.065 center center maxrows 4 font ",9" width -2
set title "Fig. 9: SSV for robust stability (real {/Symbol w}_n ± 15 %, {/Symbol z} ± 5 %)"
set label 1 sprintf("with DOB (b): peak %.3f (lower %.3f) at %.2f Hz\nwith DOB (a): peak %.3f (lower %.3f) at %.2f Hz\nwithout DOB: peak %.3f (lower %.3f) at %.2f Hz\n{/*0.9 all above 1: not robustly stable (paper: {/Symbol m} < 1 with the DOB)}", \
    dob_up, dob_lo, dob_f_up, inner_up, inner_lo, inner_f_up, nodob_up, nodob_lo, nodob_f_up) at 95, 12 left font ",9"
set arrow 1 from 95, 9 to dob_f_up * 1.02, dob_up head filled size screen 0.008,20 lc rgb "#0b4f9c"
if (exists("bump_text")) {
    set style textbox opaque noborder
    set label 2 bump_text at graph 0.44, graph 0.66 left font ",9" boxed
    set arrow 2 from dob_bump_f, 0.4 to dob_bump_f, dob_bump_mu * 1.08 head filled size screen 0.008,20 lc rgb "#000000"
}
set label 3 "{/Symbol m} = 1" at 2000, 1.25 right font ",9"
set label 4 sprintf("printed Eq. (15) Q (hypothesis), classical DOB:\npeak %.3f (lower %.3f) at %.2f Hz, brute-force k_{max} = %.3f", pq_mu_up, pq_mu_lo, pq_mu_f, pq_kmax) at 11, 0.35 left font ",9" tc rgb "#8e44ad"
set samples 2
plot dat('fig9_dob.dat')   u 1:3 w l ls 1 t "upper bound, with DOB (reading b)", \
     dat('fig9_dob.dat')   u 1:($4 > 0 ? $4 : NaN) w p pt 7 ps 0.6 lc rgb "#0b4f9c" t "lower bound, with DOB (b)", \
     dat('fig9_nodob.dat') u 1:3 w l ls 2 t "upper bound, without DOB", \
     dat('fig9_nodob.dat') u 1:($4 > 0 ? $4 : NaN) w p pt 6 ps 0.6 lc rgb "#c0392b" t "lower bound, without DOB", \
     dat('fig9_inner.dat') u 1:3 w l ls 3 t "upper bound, with DOB (reading a)", \
     dat('fig9_dob.dat')   u 1:5 w l ls 5 t "parameters as complex (D only), with DOB", \
     dat('hyp_printed_q_fig9.dat') u 1:2 w l ls 4 lw 1.2 t "upper bound, printed Eq. (15) Q (hypothesis)", \
     1 w l lc rgb "black" lw 1.5 dt 1 notitle, \
     '+' u (dob_f_up):(dob_up) w p pt 9 ps 1.3 lc rgb "#0b4f9c" notitle, \
     '+' u (inner_f_up):(inner_up) w p pt 9 ps 1.3 lc rgb "#27ae60" notitle, \
     '+' u (nodob_f_up):(nodob_up) w p pt 9 ps 1.3 lc rgb "#c0392b" notitle, \
     '+' u (pq_mu_f):(pq_mu_up) w p pt 9 ps 1.3 lc rgb "#8e44ad" notitle
