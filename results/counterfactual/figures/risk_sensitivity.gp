# risk_sensitivity: Predicted risk as the last action sweeps, decisive situations (mean, 10-90 %)
# Made by sacrwb from analysis/counterfactual-ext/risk_eval_sensitivity.csv analysis/counterfactual-ext-no-bias/risk_eval_sensitivity.csv analysis/observed/risk_eval_sensitivity.csv (see docs/results-files.md); edit and rerun with `gnuplot risk_sensitivity.gp`.
data = 'risk_sensitivity.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_sensitivity.png'
set title 'Predicted risk as the last action sweeps, decisive situations (mean, 10-90 %)'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'last acceleration (m/s^2)'
set ylabel 'P(collision)'
set key below
set bmargin 5
set yrange [0:1]
plot data index 0 using 1:3:4 with filledcurves fc rgb '#0072B2' fs transparent solid 0.20 noborder notitle, data index 0 using 1:2 with lines lc rgb '#0072B2' lw 2 title 'counterfactual-ext', \
     data index 1 using 1:3:4 with filledcurves fc rgb '#D55E00' fs transparent solid 0.20 noborder notitle, data index 1 using 1:2 with lines lc rgb '#D55E00' lw 2 title 'counterfactual-ext-no-bias', \
     data index 2 using 1:3:4 with filledcurves fc rgb '#009E73' fs transparent solid 0.20 noborder notitle, data index 2 using 1:2 with lines lc rgb '#009E73' lw 2 title 'observed'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_sensitivity.svg'
replot
unset output
