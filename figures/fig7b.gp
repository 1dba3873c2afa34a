# Fig. 7(b): steady-state tracking error y - r, same 40 kHz runs as Fig. 7(a). One panel per
# loop on one shared y-axis (without DOB, DOB reading (a), DOB reading (b); under (b) the printed
# Eq. (15) Q hypothesis), the paper's
# |y - r| < 1 nm shaded (drawn over the traces, so that it stays visible), and below them the
# running max |y - r| from the window start (the ledger's error is its last value). Every
# number printed on the figure comes from gen_fig7 (fig7_labels.gp); the dotted lines are the
# continuous-time loop on the same disturbance.
# Data: gen_fig7 -> fig7b.dat (t, e: no DOB, (a), (b), no DOB continuous, (b) continuous),
# fig7b_envelope.dat (t, running max |e| of the same five), fig7_labels.gp.
# Overlay (forensics, ours): the printed Eq. (15) Q in the classical DOB (hypothesis), same
# disturbance, rate and window: gen_hypotheses -> hyp_printed_q_fig7b.dat (t, e, running max),
# hyp_labels.gp.
data_dir = ARG1; out_file = ARG2
fig_height = 1050
load 'figures/style.gp'
load dat('fig7_labels.gp')
load dat('hyp_labels.gp')
ylim = ceil(err_nodob / 2.0) * 2.0 + 2.0
set xrange [t_ss:10]
set samples 2
set lmargin 10
set rmargin 3
set multiplot layout 4,1 title sprintf("Fig. 7(b): tracking error y - r in the steady-state window t ≥ %.3f s\n{/*0.85 (window start: the disturbance-free step error stays below %.1f nm from then on; disturbance corner %.3g Hz calibrated on the no-DOB 13 nm)}", t_ss, steady_band_nm, corner_hz)
set yrange [-ylim:ylim]
set ytics 4
set ylabel "y - r [nm]"
set format x ""
set key top right horizontal font ",9" maxcols 2
set tmargin 0.6
set bmargin 0.6
# a curve "lies under" another when they differ by less than 1 % of the plotted y-range
under_thr = 0.01 * 2 * ylim
under(d) = d < under_thr ? sprintf("lies under it (max difference %.2f nm)", d) : sprintf("differs by up to %.2f nm", d)
band = "'+' u 1:(-claim_dob_nm):(claim_dob_nm) w filledcurves fc rgb band_rgb fs transparent solid 0.55"
edge = "claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle, -claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle"
plot dat('fig7b.dat') u 1:2 w l lc rgb "#c0392b" lw 1 dt 1 t sprintf("without DOB: max |y - r| = %.2f nm (paper: 13 nm, calibrated on it)", err_nodob), \
     dat('fig7b.dat') u 1:5 w l lc rgb "#000000" lw 0.8 dt 3 t "continuous loop, ".under(ct_vs_sd_nodob_nm), \
     @band t "paper: |y - r| < 1 nm with DOB", @edge
plot dat('fig7b.dat') u 1:3 w l lc rgb "#27ae60" lw 1 dt 1 t sprintf("DOB, reading (a) inner loop: max |y - r| = %.2f nm (paper: < 1 nm)", err_inner), \
     @band notitle, @edge
plot dat('hyp_printed_q_fig7b.dat') u 1:2 w l lc rgb "#8e44ad" lw 0.8 dt 1 t sprintf("printed Eq. (15) Q (hypothesis), reading (b): max |y - r| = %.2f nm", pq_err), \
     dat('fig7b.dat') u 1:4 w l lc rgb "#0b4f9c" lw 1 dt 1 t sprintf("DOB, reading (b) classical: max |y - r| = %.2f nm (paper: < 1 nm)", err_classical), \
     dat('fig7b.dat') u 1:6 w l lc rgb "#000000" lw 0.8 dt 3 t "continuous loop, ".under(ct_vs_sd_classical_nm), \
     @band notitle, @edge
set format x "%g"
set xlabel "time [s]"
set bmargin 3.5
set yrange [0:ylim]
set ylabel "running max |y - r| [nm]"
set key bottom right vertical font ",9" maxcols 1
plot '+' u 1:(0):(claim_dob_nm) w filledcurves fc rgb band_rgb fs transparent solid 0.55 t "paper: < 1 nm with DOB", \
     claim_nodob_nm w l ls 5 lw 1.5 t "paper: 13 nm without DOB", \
     dat('fig7b_envelope.dat') u 1:2 w l ls 2 t sprintf("without DOB → %.2f nm", err_nodob), \
     dat('fig7b_envelope.dat') u 1:3 w l ls 3 t sprintf("DOB (a) → %.2f nm", err_inner), \
     dat('fig7b_envelope.dat') u 1:4 w l ls 1 t sprintf("DOB (b) → %.2f nm", err_classical), \
     dat('hyp_printed_q_fig7b.dat') u 1:3 w l ls 4 t sprintf("printed Eq. (15) Q (hypothesis), (b) → %.2f nm", pq_err)
unset multiplot
