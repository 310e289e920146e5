# training_conflict: Training conflict rate
# Made by sacrwb from curves/full.csv (see docs/results-files.md); edit and rerun with `gnuplot training_conflict.gp`.
data = 'training_conflict.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'training_conflict.png'
set title 'Training conflict rate'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'episode'
set ylabel 'conflict rate (fraction of vehicle outcomes)'
set key top right
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'full (mean over seeds, 95% interval)'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'training_conflict.svg'
replot
unset output
