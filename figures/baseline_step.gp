# Classical DOB baseline in the time domain (ours, not in the paper): one-track (100 nm) step
# with the Fig. 6 output disturbance, 40 kHz sampled-data loops, the same K_x, disturbance and
# discretization as Fig. 7 (paper_repro/lib/time_study.hpp). Top: the step (first 50 ms);
# then one panel per loop with the steady-state error y - r in the window of Fig. 7(b) on one
# shared y-axis and the paper's |y - r| < 1 nm shaded; bottom: the running max |y - r| from the
# window start (its last value is the error quoted). Numbers: gen_baseline -> baseline_labels.gp.
# Data: gen_baseline -> baseline_step.dat, baseline_steady.dat, baseline_envelope.dat.
data_dir = ARG1; out_file = ARG2
fig_height = 1250
load 'figures/style.gp'
load dat('baseline_labels.gp')
ylim = ceil(err_nodob / 2.0) * 2.0 + 2.0
set lmargin 10
set rmargin 3
set samples 2
set multiplot layout 5,1 title sprintf("Classical DOB (binomial Q) beside the loop-shaping DOB, Fig. 7 scenario (ours)\n{/*0.85 steady-state window t ≥ %.3f s (as Fig. 7(b)); disturbance corner %.3g Hz}", t_ss, corner_hz)
set tmargin 1.2
set bmargin 2.6
set xlabel "time [s]" offset 0,0.6
set ylabel "position y [nm]"
set key right bottom font ",9"
set xrange [0:0.05]
set yrange [*:*]
set label 1 "the step (first 50 ms)" at graph 0.02, graph 0.9
plot dat('baseline_step.dat') using 1:2 with lines ls 5 title "reference", \
     dat('baseline_step.dat') using 1:3 with lines ls 2 title "without DOB", \
     dat('baseline_step.dat') using 1:4 with lines ls 1 title "loop-shaping DOB (b)", \
     dat('baseline_step.dat') using 1:6 with lines ls 4 title "classical DOB (binomial Q)"
unset label 1
unset xlabel
set tmargin 0.6
set bmargin 0.6
set xrange [t_ss:10]
set yrange [-ylim:ylim]
set ytics 4
set ylabel "y - r [nm]"
set format x ""
set key top right horizontal font ",9" maxcols 2
band = "'+' u 1:(-claim_dob_nm):(claim_dob_nm) w filledcurves fc rgb band_rgb fs transparent solid 0.55"
edge = "claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle, -claim_dob_nm w l lc rgb band_edge_rgb lw 1.2 notitle"
plot dat('baseline_steady.dat') u 1:2 w l ls 2 lw 1 dt 1 t sprintf("without DOB: max |y - r| = %.2f nm", err_nodob), \
     @band t "paper: |y - r| < 1 nm with DOB", @edge
plot dat('baseline_steady.dat') u 1:3 w l ls 1 lw 1 dt 1 t sprintf("loop-shaping DOB, reading (b): max |y - r| = %.2f nm", err_ls_b), \
     @band notitle, @edge
plot dat('baseline_steady.dat') u 1:5 w l ls 4 lw 1 dt 1 t sprintf("classical DOB: max |y - r| = %.2f nm", err_classical), \
     @band notitle, @edge
set format x "%g"
set xlabel "time [s]" offset 0,0
set bmargin 3.5
set yrange [0:ylim]
set ylabel "running max |y - r| [nm]"
set key bottom right vertical font ",9"
plot '+' u 1:(0):(claim_dob_nm) w filledcurves fc rgb band_rgb t "paper: < 1 nm with DOB", \
     dat('baseline_envelope.dat') u 1:2 w l ls 2 t sprintf("without DOB → %.2f nm", err_nodob), \
     dat('baseline_envelope.dat') u 1:3 w l ls 1 t sprintf("loop-shaping (b) → %.2f nm", err_ls_b), \
     dat('baseline_envelope.dat') u 1:4 w l ls 3 t sprintf("loop-shaping (a) → %.2f nm", err_ls_a), \
     dat('baseline_envelope.dat') u 1:5 w l ls 4 t sprintf("classical → %.2f nm", err_classical)
unset multiplot
