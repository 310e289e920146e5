# attention_biased: Biased attention scores QK^T/sqrt(d) + B, layer 0, head 0 (full)
# Made by sacrwb from analysis/full/attention_l0_h0_biased.csv (see docs/results-files.md); edit and rerun with `gnuplot attention_biased.gp`.
data = 'attention_biased.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'attention_biased.png'
set title 'Biased attention scores QK^T/sqrt(d) + B, layer 0, head 0 (full)'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'key step (decision steps, 0 = oldest)'
set ylabel 'query step (decision steps, 0 = oldest)'
set cblabel 'score (-)'
set size ratio -1
unset key
set grid front
set xrange [-0.5:10-0.5]
set yrange [10-0.5:-0.5]
set palette defined (0 '#440154', 1 '#3B528B', 2 '#21918C', 3 '#5EC962', 4 '#FDE725')
plot data matrix with image
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'attention_biased.svg'
replot
unset output
