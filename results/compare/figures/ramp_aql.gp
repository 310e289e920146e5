# ramp_aql: Average queue length under rising demand
# Made by sacrwb from ramp/aim.csv ramp/fcfs.csv ramp/human.csv ramp/idm.csv ramp/sac-rwb.csv ramp/signal.csv ramp/wang.csv (see docs/results-files.md); edit and rerun with `gnuplot ramp_aql.gp`.
data = 'ramp_aql.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ramp_aql.png'
set title 'Average queue length under rising demand'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'time (s)'
set ylabel 'AQL, running mean (veh/lane)'
set y2label 'demand (veh/h)'
set y2tics
set ytics nomirror
set key top left
plot data index 0 using 1:3 with lines lc rgb '#0072B2' lw 2 title 'aim', \
     data index 1 using 1:3 with lines lc rgb '#D55E00' lw 2 title 'fcfs', \
     data index 2 using 1:3 with lines lc rgb '#009E73' lw 2 title 'human', \
     data index 3 using 1:3 with lines lc rgb '#CC79A7' lw 2 title 'idm', \
     data index 4 using 1:3 with lines lc rgb '#E69F00' lw 2 title 'sac-rwb', \
     data index 5 using 1:3 with lines lc rgb '#56B4E9' lw 2 title 'signal', \
     data index 6 using 1:3 with lines lc rgb '#F0E442' lw 2 title 'wang', \
     data index 0 using 1:2 axes x1y2 with lines dt 2 lc rgb '#777777' lw 1 title 'demand (right axis)'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ramp_aql.svg'
replot
unset output
