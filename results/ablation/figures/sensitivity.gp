# sensitivity: Action sensitivity of the predicted risk
# Made by sacrwb from analysis/full/sensitivity.csv analysis/no-bias/sensitivity.csv (see docs/results-files.md); edit and rerun with `gnuplot sensitivity.gp`.
data = 'sensitivity.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'sensitivity.png'
set title 'Action sensitivity of the predicted risk'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'last acceleration (m/s^2)'
set ylabel 'P(collision)'
set key below
set bmargin 5
plot data index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.6 title 'full', \
     data index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.6 title 'no-bias'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'sensitivity.svg'
replot
unset output
