# delay_vs_collisions: Delay (waiting vehicles included) against collision rate
# Made by sacrwb from table.csv (see docs/results-files.md); edit and rerun with `gnuplot delay_vs_collisions.gp`.
data = 'delay_vs_collisions.dat'
set terminal pngcairo size 1320,760 noenhanced font 'sans,10' background '#ffffff'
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
set multiplot layout 2,3 title 'Delay (waiting vehicles included) against collision rate'
set title 'low demand'
plot data index 0 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'idm', \
     data index 1 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 title 'human', \
     data index 2 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 title 'fcfs', \
     data index 3 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 title 'signal', \
     data index 4 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 title 'aim', \
     data index 5 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 title 'aim_slots', \
     data index 6 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 title 'allway_stop', \
     data index 7 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 title 'manager-2x2', \
     data index 8 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'manager-1x1', \
     data index 9 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 10 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 11 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 12 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 13 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 14 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 15 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 16 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 17 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     keyentry with points lc rgb '#444444' pt 7 title 'dedicated layout, paper IDM, 1x4 network', \
     keyentry with points lc rgb '#444444' pt 5 title 'dedicated layout, paper IDM, 4x4 network'
unset key
set title 'medium demand'
plot data index 18 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 19 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 20 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 21 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 22 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 23 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 24 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 25 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 26 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 27 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 28 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 29 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 30 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 31 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 32 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 33 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 34 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 35 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand'
plot data index 36 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 37 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 38 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 39 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 40 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 41 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 42 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 43 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 44 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 45 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 46 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 47 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 48 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 49 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 50 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 51 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 52 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 53 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'low demand, rv_rate 0.5'
plot data index 54 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 55 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 56 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 57 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 58 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 59 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 60 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 61 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 62 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 63 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 64 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 65 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 66 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 67 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 68 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 69 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 70 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 71 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand, rv_rate 0.5'
plot data index 72 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 73 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 74 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 75 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 76 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 77 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 78 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 79 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 80 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 81 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 82 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 83 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 84 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 85 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 86 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 87 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 88 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 89 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand, rv_rate 0.5'
plot data index 90 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 91 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 92 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 93 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 94 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 95 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 96 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 97 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 98 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 99 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 100 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 101 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 102 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 103 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 104 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 105 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 106 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 107 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset multiplot
set key top right font ',8'
set terminal svg size 1320,760 noenhanced font 'sans,10' background '#ffffff'
set output 'delay_vs_collisions.svg'
set multiplot layout 2,3 title 'Delay (waiting vehicles included) against collision rate'
set title 'low demand'
plot data index 0 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'idm', \
     data index 1 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 title 'human', \
     data index 2 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 title 'fcfs', \
     data index 3 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 title 'signal', \
     data index 4 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 title 'aim', \
     data index 5 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 title 'aim_slots', \
     data index 6 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 title 'allway_stop', \
     data index 7 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 title 'manager-2x2', \
     data index 8 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 title 'manager-1x1', \
     data index 9 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 10 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 11 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 12 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 13 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 14 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 15 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 16 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 17 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     keyentry with points lc rgb '#444444' pt 7 title 'dedicated layout, paper IDM, 1x4 network', \
     keyentry with points lc rgb '#444444' pt 5 title 'dedicated layout, paper IDM, 4x4 network'
unset key
set title 'medium demand'
plot data index 18 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 19 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 20 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 21 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 22 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 23 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 24 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 25 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 26 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 27 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 28 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 29 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 30 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 31 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 32 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 33 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 34 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 35 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand'
plot data index 36 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 37 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 38 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 39 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 40 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 41 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 42 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 43 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 44 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 45 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 46 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 47 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 48 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 49 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 50 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 51 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 52 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 53 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'low demand, rv_rate 0.5'
plot data index 54 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 55 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 56 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 57 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 58 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 59 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 60 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 61 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 62 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 63 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 64 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 65 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 66 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 67 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 68 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 69 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 70 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 71 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'medium demand, rv_rate 0.5'
plot data index 72 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 73 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 74 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 75 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 76 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 77 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 78 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 79 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 80 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 81 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 82 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 83 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 84 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 85 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 86 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 87 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 88 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 89 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset key
set title 'high demand, rv_rate 0.5'
plot data index 90 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 91 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 92 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 93 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 94 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 95 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 96 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 97 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 98 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 7 ps 1.2 lw 1.5 notitle, \
     data index 99 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 100 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#D55E00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 101 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#009E73' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 102 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#CC79A7' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 103 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#E69F00' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 104 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#56B4E9' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 105 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#F0E442' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 106 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#000000' pt 5 ps 1.2 lw 1.5 notitle, \
     data index 107 using 1:2:3:4:5:6 with xyerrorbars lc rgb '#0072B2' pt 5 ps 1.2 lw 1.5 notitle
unset multiplot
set key top right font ',8'
unset output
