# Tracking error y - r of the one-track step with the Fig. 6 disturbance at 40 kHz (the Fig. 7
# scenario), as-printed vs reconstructed design (ours), reading (b), with and without the DOB.
# Data: gen_reconstructed -> recon_step.dat (1 ms decimation of the 40 kHz run).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Tracking error, Fig. 7 scenario: as-printed vs reconstructed weights (ours)"
set xlabel "time [s]"
set ylabel "y - r [nm]"
set xrange [0:10]
set yrange [-30:30]
set key top right
plot dat('recon_step.dat') u 1:2 w l ls 2 t "as printed, without DOB", \
     ''                    u 1:3 w l ls 3 t "as printed, with DOB (b)", \
     ''                    u 1:4 w l ls 4 t "reconstructed, without DOB", \
     ''                    u 1:5 w l ls 1 t "reconstructed, with DOB (b)", \
     1 w l ls 5 t "{/Symbol \261}1 nm", -1 w l ls 5 notitle
