# ablation_reward_eff: Efficiency reward of the ablations
# Made by sacrwb from curves/full.csv curves/no-bias.csv curves/no-risk.csv (see docs/results-files.md); edit and rerun with `gnuplot ablation_reward_eff.gp`.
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
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'full', \
     data index 1 using 1:3:4 with filledcurves fc rgb '#D55E00' fs transparent solid 0.20 noborder notitle, data index 1 using 1:2 with lines lc rgb '#D55E00' lw 2 title 'no-bias', \
     data index 2 using 1:3:4 with filledcurves fc rgb '#009E73' fs transparent solid 0.20 noborder notitle, data index 2 using 1:2 with lines lc rgb '#009E73' lw 2 title 'no-risk'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_reward_eff.svg'
replot
unset output
