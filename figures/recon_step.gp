# Tracking error y - r of the one-track step with the Fig. 6 disturbance at 40 kHz (the Fig. 7
# scenario), as-printed vs reconstructed design (ours), reading (b), with and without the DOB:
# one panel per loop on one shared y-axis, the paper's |y - r| < 1 nm shaded, the step
# transient before the error window greyed (it starts far below the axis and is clipped), the
# reconstructed loops' disturbance-free step offset drawn with its value (integral action: ~0); bottom: running max |y - r|
# from the window start. Numbers: gen_reconstructed -> recon_labels.gp.
# Data: gen_reconstructed -> recon_step.dat (1 ms decimation of the 40 kHz run), recon_envelope.dat.
data_dir = ARG1; out_file = ARG2
fig_height = 1250
load 'figures/style.gp'
load dat('recon_labels.gp')
emax = err_printed_nodob > err_recon_nodob ? err_printed_nodob : err_recon_nodob
emax = emax > err_recon_b ? emax : err_recon_b
ylim = ceil(emax / 5.0) * 5.0 + 5.0
set lmargin 10
set rmargin 3
set samples 2
set multiplot layout 5,1 title sprintf("Tracking error, Fig. 7 scenario: as-printed vs reconstructed weights (ours), reading (b)\n{/*0.85 error window t ≥ %.3f s (as Fig. 7(b)); grey: the step transient (y - r = %.0f nm at t = 0, clipped)}", t_ss, step_error_at_0)
set tmargin 0.6
set bmargin 0.6
set xrange [0:10]
set yrange [-ylim:ylim]
set ytics 10
set ylabel "y - r [nm]"
set format x ""
set key top right horizontal font ",9" maxcols 2
band = "'+' u 1:(-claim_dob_nm):(claim_dob_nm) w filledcurves fc rgb band_rgb fs transparent solid 0.55"
edge = "claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle, -claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle"
set object 1 rect from 0, graph 0 to t_ss, graph 1 fc rgb "#e4e4e4" fs solid 1.0 noborder behind
plot dat('recon_step.dat') u 1:2 w l ls 2 lw 1 dt 1 t sprintf("as printed, without DOB: max |y - r| = %.2f nm", err_printed_nodob), \
     @band t "paper: |y - r| < 1 nm with DOB", @edge
plot dat('recon_step.dat') u 1:3 w l ls 3 lw 1 dt 1 t sprintf("as printed, with DOB (b): max |y - r| = %.2f nm", err_printed_b), \
     @band notitle, @edge
plot dat('recon_step.dat') u 1:4 w l ls 4 lw 1 dt 1 t sprintf("reconstructed, without DOB: max |y - r| = %.2f nm", err_recon_nodob), \
     @band notitle, @edge, \
     offset_recon_nodob w l lc rgb "#000000" lw 2 dt 2 t sprintf("disturbance-free step offset after 2 s: %.2g nm", offset_recon_nodob)
plot dat('recon_step.dat') u 1:5 w l ls 1 lw 1 dt 1 t sprintf("reconstructed, with DOB (b): max |y - r| = %.2f nm", err_recon_b), \
     @band notitle, @edge, \
     offset_recon_b w l lc rgb "#000000" lw 2 dt 2 t sprintf("disturbance-free step offset after 2 s: %.2g nm", offset_recon_b)
unset object 1
set format x "%g"
set xlabel "time [s]"
set bmargin 3.5
set xrange [t_ss:10]
set yrange [0:ylim]
set ytics 10
set ylabel "running max |y - r| [nm]"
set key bottom right vertical font ",9"
plot '+' u 1:(0):(claim_dob_nm) w filledcurves fc rgb band_rgb t "paper: < 1 nm with DOB", \
     dat('recon_envelope.dat') u 1:2 w l ls 2 t sprintf("as printed, without DOB → %.2f nm", err_printed_nodob), \
     dat('recon_envelope.dat') u 1:3 w l ls 3 t sprintf("as printed, DOB (b) → %.2f nm", err_printed_b), \
     dat('recon_envelope.dat') u 1:4 w l ls 4 t sprintf("reconstructed, without DOB → %.2f nm", err_recon_nodob), \
     dat('recon_envelope.dat') u 1:5 w l ls 1 t sprintf("reconstructed, DOB (b) → %.2f nm", err_recon_b)
unset multiplot
