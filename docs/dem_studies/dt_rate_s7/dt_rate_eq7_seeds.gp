set terminal pngcairo size 1300,560 font ',11'
set output 'dt_rate_eq7_seeds.png.tmp'
set termoption noenhanced
set datafile separator ','
set multiplot layout 1,2 title 'eq. (7) n against the time step on one specimen per seed (1500 disks; isotropic runs from the 5 kPa hold)'
set logscale x
set xrange [0.04:0.25]
set xtics (0.05, 0.1, 0.2)
set grid
set key top left font ',9'
set xlabel 'dt / dt_c'
set ylabel 'n'
set title 'fit A (regenerate_default.sh), 95 % intervals'
plot for [k=1:3] 'dt_rate_eq7_seeds.csv' u ($1==k?$2*(0.97+0.03*k):1/0):8:9:10 w yerrorlines pt 6+k t sprintf('seed %d', k), 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
set title 'fit B (fit_cases.py), 95 % intervals'
plot for [k=1:3] 'dt_rate_eq7_seeds.csv' u ($1==k?$2*(0.97+0.03*k):1/0):13:14:15 w yerrorlines pt 6+k t sprintf('seed %d', k), 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
unset multiplot
