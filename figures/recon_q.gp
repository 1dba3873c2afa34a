# Q-filter magnitude: the printed Eq. (15), ours from the as-printed weights of Eq. (13), and
# ours from the reconstructed weights (ours, not the paper's; paper_repro/lib/reconstructed.hpp).
# Data: gen_reconstructed -> recon_q.dat (f_Hz, |Q| dB printed, as-printed weights, reconstructed).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Q-filter: printed Eq. (15) vs as-printed weights vs reconstructed weights (ours)"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set xlabel "frequency [Hz]"
set ylabel "|Q(j{/Symbol w})| [dB]"
set yrange [-80:10]
set key bottom left Left reverse
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set label 1 "50 Hz" at 50, graph 0.95 offset 0.5,0
plot dat('recon_q.dat') u 1:2 w l ls 2 t "printed Eq. (15)", \
     ''                 u 1:3 w l ls 3 t "ours, as-printed weights (Eq. 13)", \
     ''                 u 1:4 w l ls 1 t "ours, reconstructed weights (ours)"
