# Output sensitivity d_out -> y (reading (b) of Fig. 3) for the as-printed and the reconstructed
# design (ours), with and without the DOB. Data: gen_reconstructed -> recon_sens.dat.
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Output sensitivity, reading (b): as-printed vs reconstructed weights (ours)"
set logscale x
set format x "10^{%L}"
set xrange [0.1:1e4]
set xlabel "frequency [Hz]"
set ylabel "|S(j{/Symbol w})| [dB]"
set yrange [-70:15]
set ytics 10
set key bottom right Left reverse
plot dat('recon_sens.dat') u 1:3 w l ls 3 t "as printed, with DOB", \
     ''                    u 1:2 w l ls 2 t "as printed, without DOB", \
     ''                    u 1:5 w l ls 1 t "reconstructed, with DOB", \
     ''                    u 1:4 w l ls 4 t "reconstructed, without DOB", \
     6 w l ls 5 t "6 dB"
