# Fig. 4(b): singular values of the controller K = W_1 K_inf W_2 (Eq. (14)): K_DOB solid,
# K_x dashed, as in the paper. Data: gen_fig4 -> fig4b.dat (f_Hz, |K_DOB| dB, |K_x| dB, ...).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Fig. 4(b): singular values of K"
set logscale x
set format x "10^{%L}"
set xrange [0.01:1e5]
set xlabel "frequency [Hz]"
set ylabel "singular value [dB]"
set key top right Left reverse
plot dat('fig4b.dat') u 1:2 w l ls 1 t "K_{DOB}", \
     ''               u 1:3 w l ls 2 t "K_x"
