# Fig. 4(a): singular values of the shaped plant G_s = W_2 G W_1 (Eq. (12)): its two channels
# L_DOB and L_x. Data: gen_fig4 -> fig4a.dat (f_Hz, |L_DOB| dB, |L_x| dB, sigma_1, sigma_2).
data_dir = ARG1; out_file = ARG2
load 'figures/style.gp'
set title "Fig. 4(a): singular values of G_s"
set logscale x
set format x "10^{%L}"
set xrange [0.01:1e5]
set xlabel "frequency [Hz]"
set ylabel "singular value [dB]"
set key top right Left reverse
set arrow 1 from 50, graph 0 to 50, graph 1 nohead ls 5
set arrow 2 from 100, graph 0 to 100, graph 1 nohead ls 5
set label 1 "50" at 50, graph 0.04 right offset -0.3,0
set label 2 "100 Hz" at 100, graph 0.04 offset 0.3,0
plot dat('fig4a.dat') u 1:2 w l ls 1 t "L_{DOB} = W_{DOB2}G_xW_{DOB1}", \
     ''               u 1:3 w l ls 2 t "L_x = W_{x2}G_xW_{x1}", \
     0 w l ls 5 notitle
