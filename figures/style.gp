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
# A script may set fig_height (PNG pixels, default 620) before loading this file for stacked
# panels; the PDF keeps the same aspect ratio (900 px <-> 5 in).
if (!exists("fig_height")) fig_height = 620
if (strlen(out_file) > 4 && out_file[strlen(out_file)-3:] eq ".pdf") {
    set terminal pdfcairo enhanced color font "Sans,9" size 5in,(5.0*fig_height/900.0)*1in linewidth 1.5
} else {
    set terminal pngcairo enhanced color font "Sans,10" size 900,fig_height linewidth 1.5
}
set output out_file
# grid: mid-grey major lines and light minor lines, visible on screen and in print
set grid xtics ytics mxtics lt 1 lc rgb "#c4c4c4" lw 0.8, lt 1 lc rgb "#e6e6e6" lw 0.6
set grid back
set border lw 1.0
# long legend samples (samplen 6): the dash patterns of styles 2-5 stay apart in grayscale
set key box opaque samplen 6 spacing 1.15
set tics nomirror out
set border 3
# line styles: 1 solid (with DOB / ours), 2 dashed (without DOB / paper), 3.. extra curves
set style line 1 lc rgb "#0b4f9c" lw 2 dt 1
set style line 2 lc rgb "#c0392b" lw 2 dt 2
set style line 3 lc rgb "#27ae60" lw 2 dt 4
set style line 4 lc rgb "#8e44ad" lw 2 dt 5
set style line 5 lc rgb "#7f7f7f" lw 1 dt 3
# the paper's bound drawn as a shaded band (e.g. |y - r| < 1 nm): fill colour and style
band_rgb = "#e0a800"
band_edge_rgb = "#6b5000"
set style fill transparent solid 0.35 noborder
# a helper for data paths
dat(name) = data_dir."/".name
