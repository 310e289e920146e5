# ablation_vs_demand_aql: Average queue length of the ablations vs demand
# Made by sacrwb from table.csv (see docs/results-files.md); edit and rerun with `gnuplot ablation_vs_demand_aql.gp`.
data = 'ablation_vs_demand_aql.dat'
set terminal pngcairo size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_vs_demand_aql.png'
set title 'Average queue length of the ablations vs demand'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'demand (veh/h)'
set ylabel 'AQL (veh/lane)'
set key top left
set offsets graph 0.03, graph 0.03, 0, 0
plot data index 0 using 1:2:3:4 with yerrorlines lc rgb '#0072B2' lw 2 pt 7 ps 0.8 title 'simulated', \
     data index 1 using 1:2:3:4 with yerrorlines lc rgb '#D55E00' lw 2 pt 7 ps 0.8 title 'simulated-l10', \
     data index 2 using 1:2:3:4 with yerrorlines lc rgb '#009E73' lw 2 pt 7 ps 0.8 title 'simulated-l30', \
     data index 3 using 1:2:3:4 with yerrorlines lc rgb '#CC79A7' lw 2 pt 7 ps 0.8 title 'full', \
     data index 4 using 1:2:3:4 with yerrorlines lc rgb '#E69F00' lw 2 pt 7 ps 0.8 title 'no-risk', \
     data index 5 using 1:2:3:4 with yerrorlines lc rgb '#56B4E9' lw 2 pt 7 ps 0.8 title 'credit'
set terminal svg size 800,500 noenhanced font 'sans,10' background '#ffffff'
set output 'ablation_vs_demand_aql.svg'
replot
unset output
