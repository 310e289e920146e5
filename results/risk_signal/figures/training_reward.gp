# training_reward: Training reward
# Made by sacrwb from curves/full.csv (see docs/results-files.md); edit and rerun with `gnuplot training_reward.gp`.
data = 'training_reward.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'training_reward.png'
set title 'Training reward'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'episode'
set ylabel 'reward per transition (-)'
set key bottom right
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'full (mean over seeds, 95% interval)'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'training_reward.svg'
replot
unset output
