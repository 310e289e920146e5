# ablation_reward_eff: Efficiency reward of the ablations
# Made by sacrwb from curves/credit.csv curves/full.csv curves/no-risk.csv curves/simulated-l10.csv curves/simulated-l30.csv curves/simulated.csv (see docs/results-files.md); edit and rerun with `gnuplot ablation_reward_eff.gp`.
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
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'credit', \
     data index 1 using 1:3:4 with filledcurves fc rgb '#D55E00' fs transparent solid 0.20 noborder notitle, data index 1 using 1:2 with lines lc rgb '#D55E00' lw 2 title 'full', \
     data index 2 using 1:3:4 with filledcurves fc rgb '#009E73' fs transparent solid 0.20 noborder notitle, data index 2 using 1:2 with lines lc rgb '#009E73' lw 2 title 'no-risk', \
     data index 3 using 1:3:4 with filledcurves fc rgb '#CC79A7' fs transparent solid 0.20 noborder notitle, data index 3 using 1:2 with lines lc rgb '#CC79A7' lw 2 title 'simulated-l10', \
     data index 4 using 1:3:4 with filledcurves fc rgb '#E69F00' fs transparent solid 0.20 noborder notitle, data index 4 using 1:2 with lines lc rgb '#E69F00' lw 2 title 'simulated-l30', \
     data index 5 using 1:3:4 with filledcurves fc rgb '#56B4E9' fs transparent solid 0.20 noborder notitle, data index 5 using 1:2 with lines lc rgb '#56B4E9' lw 2 title 'simulated'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_reward_eff.svg'
replot
unset output
