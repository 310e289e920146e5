# risk_reliability: Reliability of the predicted risk on decisive situations
# Made by sacrwb from analysis/counterfactual-ext/risk_eval_reliability.csv analysis/counterfactual-ext-no-bias/risk_eval_reliability.csv analysis/observed/risk_eval_reliability.csv (see docs/results-files.md); edit and rerun with `gnuplot risk_reliability.gp`.
data = 'risk_reliability.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_reliability.png'
set title 'Reliability of the predicted risk on decisive situations'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'mean predicted P(collision) in the bin'
set ylabel 'collision share in the bin'
set key top left
set xrange [0:1]
set yrange [0:1]
plot x with lines dt 2 lc rgb '#A6CBE3' title 'calibrated', \
     data index 0 using 1:2 with linespoints lc rgb '#0072B2' lw 2 pt 7 ps 0.8 title 'counterfactual-ext', \
     data index 1 using 1:2 with linespoints lc rgb '#D55E00' lw 2 pt 7 ps 0.8 title 'counterfactual-ext-no-bias', \
     data index 2 using 1:2 with linespoints lc rgb '#009E73' lw 2 pt 7 ps 0.8 title 'observed'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'risk_reliability.svg'
replot
unset output
