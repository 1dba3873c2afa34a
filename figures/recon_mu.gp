# Mixed real mu (upper and lower bounds) against wn +-15 %, zeta +-5 % (Fig. 9), reading (b),
# as-printed vs reconstructed weights (ours). Data: gen_reconstructed -> recon_mu_printed.dat,
# recon_mu_recon.dat (f_Hz, mu upper, mu lower).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Structured singular value (Fig. 9): as-printed vs reconstructed weights (ours)"
set logscale x
set format x "10^{%L}"
set xrange [1:1e4]
set xlabel "frequency [Hz]"
set ylabel "{/Symbol m}"
set yrange [0:2.2]
set key top right
plot dat('recon_mu_printed.dat') u 1:2 w l ls 2 t "as printed, upper", \
     ''                          u 1:3 w p ls 2 pt 1 ps 0.4 t "as printed, lower", \
     dat('recon_mu_recon.dat')   u 1:2 w l ls 1 t "reconstructed, upper", \
     ''                          u 1:3 w p ls 1 pt 1 ps 0.4 t "reconstructed, lower", \
     1 w l ls 5 t "{/Symbol m} = 1"
