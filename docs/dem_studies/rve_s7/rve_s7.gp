set terminal pngcairo size 1400,600 font ',11'
set output '/work/main/docs/dem_studies/rve_s7/rve_s7.png'
set datafile separator ','
set multiplot layout 1,2 title 'RVE size at p = 50 kPa (walls): s4 (open) against s7 (filled)'
set logscale x
set xrange [300:30000]
set grid
set key bottom right
set xlabel 'disks'
set ylabel 'sigma_1/sigma_3 (0.5 % window, walls)'
set yrange [1.5:2.35]
plot '/work/main/docs/dem_studies/rve_s7/rve_s4_points.csv' every ::1 using 1:5 with points pt 6 ps 1.5 lc rgb '#1f77b4' title 'peak, s4', \
     '/work/main/docs/dem_studies/rve_s7/rve_s7.csv' every ::1 using 1:5 with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'peak, s7', \
     '/work/main/docs/dem_studies/rve_s7/rve_s7.csv' every ::1 using 1:6 with points pt 5 ps 1.2 lc rgb '#9467bd' title 'peak Love-Weber, s7', \
     '/work/main/docs/dem_studies/rve_s7/rve_s4_points.csv' every ::1 using 1:8 with points pt 8 ps 1.3 lc rgb '#d62728' title 'residual (last 2 %), s4', \
     '/work/main/docs/dem_studies/rve_s7/rve_s7.csv' every ::1 using 1:8 with points pt 9 ps 1.3 lc rgb '#d62728' title 'residual (last 2 %), s7', \
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
set ylabel 'void ratio e0 at 5 kPa'
set yrange [0.2:0.275]
set key top right
plot '/work/main/docs/dem_studies/rve_s7/rve_s4_points.csv' every ::1 using 1:3 with points pt 6 ps 1.5 lc rgb '#2ca02c' title 'e0, s4', \
     '/work/main/docs/dem_studies/rve_s7/rve_s7.csv' every ::1 using 1:3 with points pt 7 ps 1.5 lc rgb '#2ca02c' title 'e0, s7', \
     0.2685 with lines dt 2 lc rgb '#888888' title 'paper e0 0.2685'
unset multiplot
