# ablation_reward_eff: Efficiency reward of the ablations
# Made by sacrwb from curves/both-credit.csv curves/both-test.csv curves/both.csv curves/credit.csv curves/kinematic-test.csv curves/kinematic.csv curves/off.csv curves/risk-test.csv curves/risk.csv curves/tau0.5-test.csv curves/tau0.9-test.csv (see docs/results-files.md); edit and rerun with `gnuplot ablation_reward_eff.gp`.
data = 'ablation_reward_eff.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_reward_eff.png'
set title 'Efficiency reward of the ablations'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'episode'
set ylabel 'efficiency reward per transition (-)'
set key bottom right
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'both-credit', \
     data index 1 using 1:3:4 with filledcurves fc rgb '#D55E00' fs transparent solid 0.20 noborder notitle, data index 1 using 1:2 with lines lc rgb '#D55E00' lw 2 title 'both-test', \
     data index 2 using 1:3:4 with filledcurves fc rgb '#009E73' fs transparent solid 0.20 noborder notitle, data index 2 using 1:2 with lines lc rgb '#009E73' lw 2 title 'both', \
     data index 3 using 1:3:4 with filledcurves fc rgb '#CC79A7' fs transparent solid 0.20 noborder notitle, data index 3 using 1:2 with lines lc rgb '#CC79A7' lw 2 title 'credit', \
     data index 4 using 1:3:4 with filledcurves fc rgb '#E69F00' fs transparent solid 0.20 noborder notitle, data index 4 using 1:2 with lines lc rgb '#E69F00' lw 2 title 'kinematic-test', \
     data index 5 using 1:3:4 with filledcurves fc rgb '#56B4E9' fs transparent solid 0.20 noborder notitle, data index 5 using 1:2 with lines lc rgb '#56B4E9' lw 2 title 'kinematic', \
     data index 6 using 1:3:4 with filledcurves fc rgb '#F0E442' fs transparent solid 0.20 noborder notitle, data index 6 using 1:2 with lines lc rgb '#F0E442' lw 2 title 'off', \
     data index 7 using 1:3:4 with filledcurves fc rgb '#000000' fs transparent solid 0.20 noborder notitle, data index 7 using 1:2 with lines lc rgb '#000000' lw 2 title 'risk-test', \
     data index 8 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 8 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'risk', \
     data index 9 using 1:3:4 with filledcurves fc rgb '#D55E00' fs transparent solid 0.20 noborder notitle, data index 9 using 1:2 with lines lc rgb '#D55E00' lw 2 title 'tau0.5-test', \
     data index 10 using 1:3:4 with filledcurves fc rgb '#009E73' fs transparent solid 0.20 noborder notitle, data index 10 using 1:2 with lines lc rgb '#009E73' lw 2 title 'tau0.9-test'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_reward_eff.svg'
replot
unset output
