# Shared style for every figure. A figure script is run as
#     gnuplot -c figures/NAME.gp DATA_DIR OUT_FILE
# and starts with `load 'figures/style.gp'` (Make runs gnuplot from the repository root).
# The terminal follows the extension of OUT_FILE: .png -> pngcairo, .pdf -> pdfcairo.
# Do not `reset` after loading this file.
# gnuplot 5.4 clears ARG1/ARG2 inside a `load`ed file, so a figure script sets
#     data_dir = ARG1; out_file = ARG2
# before its `load 'figures/style.gp'`; the lines below only fill them in when it did not.
if (!exists("data_dir")) data_dir = ARG1
if (!exists("out_file")) out_file = ARG2
if (strlen(out_file) > 4 && out_file[strlen(out_file)-3:] eq ".pdf") {
    set terminal pdfcairo enhanced color font "Sans,9" size 5in,3.4in linewidth 1.5
} else {
    set terminal pngcairo enhanced color font "Sans,10" size 900,620 linewidth 1.5
}
set output out_file
set grid xtics ytics mxtics lc rgb "#d0d0d0" lw 0.7
set border lw 1.0
set key box opaque samplen 3 spacing 1.1
set tics nomirror out
set border 3
# line styles: 1 solid (with DOB / ours), 2 dashed (without DOB / paper), 3.. extra curves
set style line 1 lc rgb "#0b4f9c" lw 2 dt 1
set style line 2 lc rgb "#c0392b" lw 2 dt 2
set style line 3 lc rgb "#27ae60" lw 2 dt 4
set style line 4 lc rgb "#8e44ad" lw 2 dt 5
set style line 5 lc rgb "#7f7f7f" lw 1 dt 3
# a helper for data paths
dat(name) = data_dir."/".name
