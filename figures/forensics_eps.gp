# Forensics (ours): the rounding envelope of eps_max. Every coefficient of the weights of Eq. (13)
# is printed with two significant digits; each Monte Carlo sample draws all of them uniformly in
# their rounding intervals (half a unit of the second digit) and computes eps_max (Eq. (5)) of
# each channel, and eps_max(G_s) = min of the two (G_s is block diagonal). Histograms of the
# samples against the paper's 0.626; the thin ticks at the ends are the envelopes including
# every vertex of the rounding boxes. Numbers: gen_forensics -> forensics_labels.gp.
# Data: gen_forensics -> forensics_mc_x.dat, forensics_mc_dob.dat, forensics_mc_gs.dat.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
load dat('forensics_labels.gp')
set title sprintf("Forensics: eps_{max} with every printed weight coefficient anywhere in its rounding interval\n{/*0.85 %d Monte Carlo samples per channel; paper's eps_{max} = %.3f, ours (as printed) %.4f}", samples_x, paper_eps, eps_gs_nominal)
xlo = eps_x_lo - 0.01
xhi = (eps_dob_hi > paper_eps ? eps_dob_hi : paper_eps) + 0.01
set xrange [xlo:xhi]
set xlabel "eps_{max}"
set ylabel "samples per bin"
set yrange [0:*]
binw = (xhi - xlo) / 120.0
bin(x) = binw * floor(x / binw) + binw / 2.0
set style fill transparent solid 0.45 border
set boxwidth binw
set key below maxrows 2 font ",9" width -3
set samples 2
set arrow 1 from paper_eps, graph 0 to paper_eps, graph 1 nohead lc rgb "#000000" lw 2 dt 1
set label 1 sprintf("paper: %.3f ± %.4f (printed digits)", paper_eps, paper_eps_tol) at paper_eps, graph 0.95 left offset 0.5,0 font ",9"
set object 1 rect from paper_eps - paper_eps_tol, graph 0 to paper_eps + paper_eps_tol, graph 1 fc rgb "#bbbbbb" fs transparent solid 0.35 noborder behind
set arrow 2 from eps_gs_nominal, graph 0 to eps_gs_nominal, graph 0.8 nohead lc rgb "#0b4f9c" lw 1.5 dt 2
set label 2 sprintf("ours, as printed: eps_{max}(G_s) = %.4f (feedback channel)", eps_gs_nominal) at 0.63, graph 0.8 left font ",9" tc rgb "#0b4f9c"
set arrow 5 from 0.6295, graph 0.8 to eps_gs_nominal, graph 0.8 head filled size screen 0.008,20 lc rgb "#0b4f9c"
set arrow 3 from eps_dob_nominal, graph 0 to eps_dob_nominal, graph 0.85 nohead lc rgb "#27ae60" lw 1.5 dt 2
set label 3 sprintf("DOB channel, as printed %.4f", eps_dob_nominal) at eps_dob_nominal, graph 0.9 center font ",9" tc rgb "#27ae60"
set label 4 sprintf("largest eps_{max}(G_s) in the envelope: %.4f < %.3f", eps_gs_hi, paper_eps) at 0.63, graph 0.7 left font ",9"
plot dat('forensics_mc_gs.dat')  u (bin($1)):(1.0) smooth frequency w boxes lc rgb "#0b4f9c" t (gs_from_dob == 0 ? "eps_{max}(G_s) = min of the channels (= feedback channel in every sample: under it)" : sprintf("eps_{max}(G_s) = min of the channels (the DOB channel in %d samples)", gs_from_dob)), \
     dat('forensics_mc_x.dat')   u (bin($1)):(1.0) smooth frequency w boxes lc rgb "#c0392b" t "feedback channel W_{x2}G_xW_{x1}", \
     dat('forensics_mc_dob.dat') u (bin($1)):(1.0) smooth frequency w boxes lc rgb "#27ae60" t "DOB channel W_{DOB2}G_xW_{DOB1}", \
     '+' u (eps_x_hi):(0) w p pt 9 ps 1.6 lc rgb "#c0392b" t sprintf("envelope ends, incl. all %d vertices", vertices_x), \
     '+' u (eps_x_lo):(0) w p pt 9 ps 1.6 lc rgb "#c0392b" notitle, \
     '+' u (eps_dob_lo):(0) w p pt 9 ps 1.6 lc rgb "#27ae60" notitle, \
     '+' u (eps_dob_hi):(0) w p pt 9 ps 1.6 lc rgb "#27ae60" notitle
