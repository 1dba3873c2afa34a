# Forensics (ours): how much the Fig. 7 verdict depends on the unknown disturbance. Every
# disturbance (several seeds x Butterworth order 1 to 4) is recalibrated on its own so that the
# no-DOB error is the paper's 13 nm; the DOB errors on it (reading (a), reading (b), and the
# printed Eq. (15) Q in the classical DOB) against its calibrated corner, with the paper's
# < 1 nm shaded. Numbers: gen_disturbance_sweep -> dist_sweep_labels.gp.
# Data: gen_disturbance_sweep -> dist_sweep.dat (index seed order corner_Hz, errors: no DOB, (a), (b), printed Q).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
load dat('dist_sweep_labels.gp')
set title sprintf("Forensics: the DOB's tracking error over %d disturbances, each recalibrated to 13 nm without DOB\n{/*0.85 seeds x spectrum order 1..4 (symbol shapes); window t ≥ %.3f s, 40 kHz; corners %.3g .. %.3g Hz}", n_dist, t_ss, corner_lo, corner_hi)
set logscale x
set xrange [corner_lo / 2.0 : corner_hi * 2.0]
set xlabel "calibrated corner frequency of the disturbance [Hz]"
set ylabel "max |y - r| in the window [nm]"
set yrange [0:claim_nodob_nm * 1.25]
set key below horizontal maxcols 3 font ",9" width -2 spacing 1.2
set samples 2
# point type by spectrum order: open circle, filled circle, open square, filled square
opt(n) = n == 1 ? 6 : n == 2 ? 7 : n == 3 ? 4 : 5
set label 1 sprintf("reading (b): %.2f .. %.2f nm\nreading (a): %.2f .. %.2f nm\nprinted Eq. (15) Q: %.2f .. %.2f nm\n(paper: < %.0f nm)", b_lo, b_hi, a_lo, a_hi, q_lo, q_hi, claim_dob_nm) at graph 0.03, graph 0.35 left font ",9"
plot '+' u 1:(0):(claim_dob_nm) w filledcurves fc rgb band_rgb fs transparent solid 0.55 t "paper: < 1 nm with DOB", \
     claim_nodob_nm w l ls 5 lw 1.5 t "13 nm without DOB (each disturbance calibrated on it)", \
     dat('dist_sweep.dat') u 4:7:(opt($3)) w p pt variable ps 1.3 lc rgb "#0b4f9c" notitle, \
     dat('dist_sweep.dat') u 4:6:(opt($3)) w p pt variable ps 1.3 lc rgb "#27ae60" notitle, \
     dat('dist_sweep.dat') u 4:8:(opt($3)) w p pt variable ps 1.3 lc rgb "#8e44ad" notitle, \
     NaN w p pt 7 ps 1.3 lc rgb "#0b4f9c" t "DOB, reading (b)", \
     NaN w p pt 7 ps 1.3 lc rgb "#27ae60" t "DOB, reading (a)", \
     NaN w p pt 7 ps 1.3 lc rgb "#8e44ad" t "printed Eq. (15) Q (hypothesis)", \
     NaN w p pt opt(1) ps 1.3 lc rgb "black" t "spectrum order 1", \
     NaN w p pt opt(2) ps 1.3 lc rgb "black" t "order 2", \
     NaN w p pt opt(3) ps 1.3 lc rgb "black" t "order 3", \
     NaN w p pt opt(4) ps 1.3 lc rgb "black" t "order 4"
