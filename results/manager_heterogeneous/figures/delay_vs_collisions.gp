# delay_vs_collisions: Delay (waiting vehicles included) against collision rate
# Made by sacrwb from table.csv (see docs/results-files.md); edit and rerun with `gnuplot delay_vs_collisions.gp`.
data = 'delay_vs_collisions.dat'
set terminal pngcairo size 1320,1140 noenhanced font 'sans,10' background '#ffffff'
set output 'delay_vs_collisions.png'
set grid lc rgb '#dddddd'
set border lc rgb '#444444'
set datafile missing 'NaN'
set key opaque box lc rgb '#cccccc' samplen 3
set xlabel 'collision rate (%)'
set ylabel 'delay (s)'
set key top right font ',8'
set xrange [0:*]
set yrange [0:*]
set offsets 0, graph 0.08, graph 0.3, 0
set multiplot layout 3,3 title 'Delay (waiting vehicles included) against collision rate'
set title 'medium demand (1200 veh/h), rv_rate 0.25'
plot data index 0 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'human', \
     data index 1 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 title 'fcfs', \
     data index 2 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 title 'signal', \
     data index 3 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 title 'aim', \
     data index 4 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 title 'safe-sac', \
     data index 5 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 title 'safe-sac fixed', \
     data index 6 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 title 'safe-sac blend -0.25'
unset key
set title 'high demand (2400 veh/h), rv_rate 0.25'
plot data index 7 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 8 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 9 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 10 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 11 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 12 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 13 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h), rv_rate 0.5'
plot data index 14 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 15 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 16 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 17 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 18 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 19 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 20 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h), rv_rate 0.5'
plot data index 21 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 22 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 23 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 24 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 25 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 26 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 27 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h), rv_rate 0.75'
plot data index 28 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 29 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 30 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 31 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 32 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 33 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 34 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h), rv_rate 0.75'
plot data index 35 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 36 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 37 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 38 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 39 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 40 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 41 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h)'
plot data index 42 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 43 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 44 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 45 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 46 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 47 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 48 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h)'
plot data index 49 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 50 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 51 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 52 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 53 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 54 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 55 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset multiplot
set key top right font ',8'
set terminal svg size 1320,1140 noenhanced font 'sans,10' background '#ffffff'
set output 'delay_vs_collisions.svg'
set multiplot layout 3,3 title 'Delay (waiting vehicles included) against collision rate'
set title 'medium demand (1200 veh/h), rv_rate 0.25'
plot data index 0 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'human', \
     data index 1 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 title 'fcfs', \
     data index 2 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 title 'signal', \
     data index 3 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 title 'aim', \
     data index 4 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 title 'safe-sac', \
     data index 5 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 title 'safe-sac fixed', \
     data index 6 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 title 'safe-sac blend -0.25'
unset key
set title 'high demand (2400 veh/h), rv_rate 0.25'
plot data index 7 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 8 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 9 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 10 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 11 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 12 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 13 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h), rv_rate 0.5'
plot data index 14 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 15 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 16 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 17 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 18 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 19 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 20 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h), rv_rate 0.5'
plot data index 21 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 22 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 23 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 24 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 25 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 26 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 27 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h), rv_rate 0.75'
plot data index 28 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 29 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 30 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 31 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 32 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 33 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 34 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h), rv_rate 0.75'
plot data index 35 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 36 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 37 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 38 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 39 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 40 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 41 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand (1200 veh/h)'
plot data index 42 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 43 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 44 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 45 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 46 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 47 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 48 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand (2400 veh/h)'
plot data index 49 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 50 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 51 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 52 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 53 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 54 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 55 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle
unset multiplot
set key top right font ',8'
unset output
