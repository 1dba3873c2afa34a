# Fig. 4(a): singular values of the shaped plant G_s = W_2 G W_1 (Eq. (12)): its two channels
# L_DOB and L_x, on a grid refined at the lightly damped poles and zeros (the peak is the true
# one). The paper's bandwidths (50 Hz, 100 Hz) are the dotted lines; our 0 dB crossings are
# marked, and the one the ledger's bandwidth rows use is named. Numbers: gen_fig4 ->
# fig4_labels.gp. Data: gen_fig4 -> fig4a.dat (f_Hz, |L_DOB| dB, |L_x| dB, sigma_1, sigma_2).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
load dat('fig4_labels.gp')
set title "Fig. 4(a): singular values of G_s (the target loop shapes L_{DOB}, L_x)"
set logscale x
set format x "10^{%L}"
set xrange [0.01:1e5]
set yrange [-100:60]
set ytics 20
set xlabel "frequency [Hz]"
set ylabel "singular value [dB]"
set key bottom left Left reverse font ",9"
set samples 2
set arrow 1 from paper_bw_dob, graph 0 to paper_bw_dob, graph 1 nohead ls 5
set arrow 2 from paper_bw_x, graph 0 to paper_bw_x, graph 1 nohead ls 5
set label 1 sprintf("paper: %g Hz (L_{DOB})", paper_bw_dob) at paper_bw_dob, graph 0.97 right offset -0.3,0 font ",9"
set label 2 sprintf("paper: %g Hz (L_x)", paper_bw_x) at paper_bw_x, graph 0.91 left offset 0.3,0 font ",9"
c2 = exists("cross_dob_2") ? cross_dob_2 : NaN
c3 = exists("cross_dob_3") ? cross_dob_3 : NaN
if (n_cross_dob >= 3) {
    set label 3 sprintf("ours: L_{DOB} crosses 0 dB %d times: first at %.1f Hz\n(the ledger's ld\\_bandwidth\\_hz), then up at %.1f Hz\nand down again at %.1f Hz around the plant's mode", n_cross_dob, ledger_bw_dob, c2, c3) \
        at ledger_bw_dob, -25 right offset -1,0 font ",9"
} else {
    set label 3 sprintf("ours: L_{DOB} crosses 0 dB at %.1f Hz\n(the ledger's ld\\_bandwidth\\_hz)", ledger_bw_dob) at ledger_bw_dob, -25 right offset -1,0 font ",9"
}
set arrow 4 from ledger_bw_dob, -20 to ledger_bw_dob, -1.5 head filled size screen 0.008,20 lc rgb "#0b4f9c"
set label 5 sprintf("ours: L_x at %.1f Hz\n(lx\\_bandwidth\\_hz)", ledger_bw_x) at ledger_bw_x, 20 left offset 1,0 font ",9"
set arrow 6 from ledger_bw_x * 1.3, 16 to ledger_bw_x, 1.5 head filled size screen 0.008,20 lc rgb "#c0392b"
set label 7 sprintf("peak %.1f dB at %.1f Hz", peak_dob_db, peak_dob_hz) at peak_dob_hz, peak_dob_db left offset 1.2,0.3 font ",9"
plot dat('fig4a.dat') u 1:2 w l ls 1 t "L_{DOB} = W_{DOB2}G_xW_{DOB1}", \
     ''               u 1:3 w l ls 2 t "L_x = W_{x2}G_xW_{x1}", \
     0 w l ls 5 notitle, \
     '+' u (ledger_bw_dob):(0) w p pt 7 ps 1.1 lc rgb "#0b4f9c" t "0 dB crossing used by the ledger", \
     '+' u (c2):(0) w p pt 6 ps 1.1 lc rgb "#0b4f9c" t "further crossings of L_{DOB} (around the mode)", \
     '+' u (c3):(0) w p pt 6 ps 1.1 lc rgb "#0b4f9c" notitle, \
     '+' u (ledger_bw_x):(0) w p pt 7 ps 1.1 lc rgb "#c0392b" notitle
