# risk_loss: Risk-model loss, biased vs standard attention
# Made by sacrwb from curves/full.csv (see docs/results-files.md); edit and rerun with `gnuplot risk_loss.gp`.
data = 'risk_loss.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_loss.png'
set title 'Risk-model loss, biased vs standard attention'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'episode'
set ylabel 'risk-model loss (-)'
set key top right
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'full (biased attention)'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_loss.svg'
replot
unset output
