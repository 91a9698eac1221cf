set terminal pngcairo size 1000,650 font ',12'
set output '/work/main/docs/dem_studies/rate.png'
set datafile separator ','
set logscale x
set key top left
set xlabel 'inertial number I'
set ylabel 'peak sigma_1/sigma_3 (0.5 % window)'
set title 'Rate study: 500 disks, p = 50 kPa, eps1 to 5 %, same packing'
plot '/work/main/docs/dem_studies/rate.csv' every ::1 using 2:3 with linespoints pt 7 ps 1.5 title 'walls', \
     '' every ::1 using 2:4 with linespoints pt 5 ps 1.3 title 'Love-Weber', \
     2.2 with lines dt 2 lc rgb '#888888' title 'paper 2.2'
