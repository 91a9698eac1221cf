set terminal pngcairo size 2500,1000 font ',11'
set output 'dt_rate_fits.png.tmp'
set termoption noenhanced
set multiplot layout 2,5 title 'DEM, 1500 disks, seed 1, p = 50 kPa: peak, kappa and n (95 % intervals), void ratio and cost against the time step (top) and the loading rate (bottom)'
set grid
set key top left font ',9'
set logscale x
set format x '%g'
set xlabel 'dt / dt_c (I = 1e-3)'
set xrange [0.035:0.28]
unset arrow; unset label
set arrow from 0.2566, graph 0 to 0.2566, graph 1 nohead dt 3 lc rgb 'black'
set label 'stability limit' at 0.25, graph 0.5 right font ',9'
set ylabel 'peak sigma_1/sigma_3 (walls, 0.5 % window)'
plot 'dt_rate_fits_plot.dat' u ($1==0?$2:1/0):3 w linespoints pt 7 ps 1.3 t 'peak of the shear run', '' u ($1==2?$2*0.97:1/0):3 w linespoints pt 4 dt 4 lc rgb '#2ca02c' t 'same specimen for every dt'
unset arrow; unset label
set ylabel 'kappa = a/b (total normalisation)'
plot 'dt_rate_fits_plot.dat' u ($1==0?$2:1/0):5:6:7 w yerrorlines pt 7 ps 1.3 t 'fit A (regenerate_default.sh)', '' u ($1==0?$2*1.06:1/0):11:12:13 w yerrorlines pt 6 dt 2 t 'fit B (fit_cases.py, starts 50/100/200)', '' u ($1==2?$2*0.97:1/0):5:6:7 w yerrorlines pt 4 dt 4 lc rgb '#2ca02c' t 'fit A, same specimen', 0.813 dt 3 lc rgb 'red' t 'paper 0.813'
set ylabel 'n of eqs. (7), (10)'
plot 'dt_rate_fits_plot.dat' u ($1==0?$2:1/0):8:9:10 w yerrorlines pt 7 ps 1.3 t 'fit A', '' u ($1==0?$2*1.06:1/0):14:15:16 w yerrorlines pt 6 dt 2 t 'fit B', '' u ($1==2?$2*0.97:1/0):8:9:10 w yerrorlines pt 4 dt 4 lc rgb '#2ca02c' t 'fit A, same specimen', 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
set ylabel 'void ratio'
plot 'dt_rate_fits_plot.dat' u ($1==0?$2:1/0):17 w linespoints pt 7 t 'e0 at 5 kPa', '' u ($1==0?$2:1/0):18 w linespoints pt 5 t 'e at the start of shearing (50 kPa)', '' u ($1==2?$2*0.97:1/0):18 w linespoints pt 4 dt 4 lc rgb '#2ca02c' t 'e at 50 kPa, same specimen'
set ylabel 'seconds'
set logscale y
plot 'dt_rate_fits_plot.dat' u ($1==0?$2:1/0):19 w linespoints pt 7 t 'CPU, isotropic + shear run', '' u ($1==0?$2:1/0):20 w linespoints pt 6 dt 2 t 'wall (nice 10, loaded)', '' u ($1==0?$2:1/0):21 w linespoints pt 5 t 'CPU, shear run', '' u ($1==2?$2*0.97:1/0):19 w linespoints pt 4 dt 4 lc rgb '#2ca02c' t 'CPU, same specimen (no preparation)'
unset logscale y
set xlabel 'inertial number I of shearing (dt = 0.1 dt_c)'
set xrange [2e-4:4.5e-3]
unset arrow; unset label
set ylabel 'peak sigma_1/sigma_3 (walls, 0.5 % window)'
plot 'dt_rate_fits_plot.dat' u ($1==1?$2:1/0):3 w linespoints pt 7 ps 1.3 t 'peak of the shear run'
unset arrow; unset label
set ylabel 'kappa = a/b (total normalisation)'
plot 'dt_rate_fits_plot.dat' u ($1==1?$2:1/0):5:6:7 w yerrorlines pt 7 ps 1.3 t 'fit A (regenerate_default.sh)', '' u ($1==1?$2*1.06:1/0):11:12:13 w yerrorlines pt 6 dt 2 t 'fit B (fit_cases.py, starts 50/100/200)', 0.813 dt 3 lc rgb 'red' t 'paper 0.813'
set ylabel 'n of eqs. (7), (10)'
plot 'dt_rate_fits_plot.dat' u ($1==1?$2:1/0):8:9:10 w yerrorlines pt 7 ps 1.3 t 'fit A', '' u ($1==1?$2*1.06:1/0):14:15:16 w yerrorlines pt 6 dt 2 t 'fit B', 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
set ylabel 'void ratio'
plot 'dt_rate_fits_plot.dat' u ($1==1?$2:1/0):17 w linespoints pt 7 t 'e0 at 5 kPa', '' u ($1==1?$2:1/0):18 w linespoints pt 5 t 'e at the start of shearing (50 kPa)'
set ylabel 'seconds'
set logscale y
plot 'dt_rate_fits_plot.dat' u ($1==1?$2:1/0):19 w linespoints pt 7 t 'CPU, isotropic + shear run', '' u ($1==1?$2:1/0):20 w linespoints pt 6 dt 2 t 'wall (nice 10, loaded)', '' u ($1==1?$2:1/0):21 w linespoints pt 5 t 'CPU, shear run'
unset logscale y
unset multiplot
